# Fig. 11 (docs/MODEL.md §8): pitch torque tau_q = 1 N m with and without the k_m coupling.
name: fig11
figure: "11"
title: "Fig. 11: pitch torque tau_q = 1 N m, k_m = 0 vs 0.1 N m/rad"
claim: >
  With the coupling k_m the pitch motion of the vehicle changes the response of the end
  effector: without coupling link 1 keeps its angle, with k_m = 0.1 it deviates and the end
  effector moves differently.
note: >
  The claim is about the vehicle moving the arm; the k_m reaction on the vehicle (below 1e-3 N
  m against tau_q = 1 N m) is not observable here and is tested in Fig 10.
preset: paper
overrides:
  coupling: km
inputs:
  tau_q: 1.0
duration: 60.0
output_rate: 20.0
variants:
  - {name: k_m=0, style: dashed, label: "no coupling", overrides: {k_m: 0.0}}
  - {name: k_m=0.1, style: solid, label: "k_m = 0.1", overrides: {k_m: 0.1}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  # the unactuated, uncoupled arm keeps alpha(0) (to round-off: |d alpha2| ~ 1e-32 rad)
  - {name: stays, variants: [k_m=0], quantities: [alpha1, alpha2], tol: 1.0e-12}
  - {name: changes, variants: [k_m=0.1], quantities: [alpha1], min_change: 1.0e-3}
  - {name: deviation_order, reference: k_m=0, order: [k_m=0.1], quantities: [x_e, y_e, z_e]}
  # the spring pulls the unactuated link 1 along with the pitch: d alpha1 -> d theta
  - {name: link_follows_pitch, variants: [k_m=0.1], rtol: 0.2}
