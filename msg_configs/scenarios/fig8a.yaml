# Fig. 8a (MODEL.md §8): decoupled UVMS, surge force f_u = 1 N (hull added-mass Coriolis off).
name: fig8a
figure: 8a
title: "Fig. 8a: surge force f_u = 1 N, coupling neglected"
claim: >
  A surge force f_u = 1 N translates the vehicle along the i-axis and, consequently, the end
  effector along i (x_e); nothing else changes. The surge speed tends to the terminal speed
  where drag balances 1 N.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  f_u: 1.0
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stays, variants: [base], quantities: [y, z, phi, theta, psi, y_e, z_e],
     relative: [x], tol: 1.0e-3}
  - {name: follows, variants: [base], quantity: x_e, leader: x, rtol: 1.0e-3}
  - {name: terminal_speed, variant: base, axis: u, force: 1.0, rtol: 0.01}
