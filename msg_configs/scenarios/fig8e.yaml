# Fig. 8e (docs/MODEL.md §8): decoupled UVMS, pitch torque tau_q = 1 N m.
name: fig8e
figure: 8e
title: "Fig. 8e: pitch torque tau_q = 1 N m, coupling neglected"
claim: >
  A pitch torque tau_q = 1 N m rotates the vehicle about j (theta oscillates about its static
  angle); the end effector moves along i and k, y_e stays 0.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  tau_q: 1.0
variants:
  - {name: base, label: "tau_q = 1 N m"}
  - {name: no_viv, label: "tau_q = 1 N m, no VIV", plot: false, overrides: {viv_hull: false}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: static_angle, variant: base, quantity: theta, torque: 1.0, rtol: 0.05}
  - {name: changes, variants: [base], quantities: [x_e, z_e], min_change: 1.0e-3}
  # y_e = 0 up to the VIV lift along j that the (pitch-induced) heave velocity creates;
  # exactly 0 without VIV (variant no_viv)
  - {name: stays, variants: [base], quantities: [y_e, y], relative: [x_e], tol: 1.0e-3}
  - {name: stays, variants: [no_viv], quantities: [y_e, y, phi, psi], tol: 0.0}
