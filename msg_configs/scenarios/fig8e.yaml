# Fig. 8e (MODEL.md §8): decoupled UVMS, pitch torque tau_q = 1 N m.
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
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: static_angle, variant: base, quantity: theta, torque: 1.0, rtol: 0.05}
  - {name: changes, variants: [base], quantities: [x_e, z_e], min_change: 1.0e-3}
  - {name: stays, variants: [base], quantities: [y_e, y, phi, psi], tol: 1.0e-12}
