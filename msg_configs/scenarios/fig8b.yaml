# Fig. 8b (docs/MODEL.md §8): decoupled UVMS, sway force f_v = 1 N; VIV along k.
name: fig8b
figure: 8b
title: "Fig. 8b: sway force f_v = 1 N, coupling neglected"
claim: >
  A sway force f_v = 1 N translates the vehicle along j, which sheds vortices: the vehicle
  vibrates along k. The end effector is translated along j and vibrates along k.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  f_v: 1.0
variants:
  - {name: base, label: "f_v = 1 N"}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: terminal_speed, variant: base, axis: v, force: 1.0, rtol: 0.01}
  - {name: monotonic, variants: [base], quantity: y}
  - {name: viv_frequency, variants: [base], quantity: z, strouhal: 2.0}
  - {name: follows, variants: [base], quantity: y_e, leader: y, rtol: 0.01}
  - {name: transmitted, variants: [base], quantity: z_e, leader: z, min_ratio: 0.5}
