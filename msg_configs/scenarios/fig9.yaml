# Fig. 9 (docs/MODEL.md §8): decoupled UVMS, the arm driven by tau_beta = 0.01 sin 0.5t [R].
name: fig9
figure: "9"
title: "Fig. 9: arm motion (tau_beta = 0.01 sin 0.5t N m) with coupling neglected"
claim: >
  When the coupling between the vehicle and the manipulator is neglected, the movements of the
  manipulator have no influence on the vehicle: its pitch (and every other vehicle state)
  stays exactly 0.
preset: paper
overrides:
  coupling: none
inputs:
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
  tau_beta2: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 60.0
output_rate: 20.0
variants:
  - {name: base, label: "tau_beta = 0.01 sin 0.5t N m"}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stays, variants: [base], quantities: [x, y, z, phi, theta, psi, u, v, w, p, q, r],
     tol: 0.0}
  - {name: changes, variants: [base], quantities: [alpha1, x_e, z_e], min_change: 1.0e-3}
