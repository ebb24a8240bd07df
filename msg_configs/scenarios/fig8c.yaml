# Fig. 8c (docs/MODEL.md §8): decoupled UVMS, heave force f_w = 1 N; VIV along j.
name: fig8c
figure: 8c
title: "Fig. 8c: heave force f_w = 1 N, coupling neglected"
claim: >
  A heave force f_w = 1 N moves the vehicle along k; the vehicle also vibrates along j (VIV),
  and the vibration is transmitted to the end effector (y_e).
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  f_w: 1.0
variants:
  - {name: base, label: "f_w = 1 N"}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: terminal_speed, variant: base, axis: w, force: 1.0, rtol: 0.01}
  - {name: monotonic, variants: [base], quantity: z}
  - {name: viv_frequency, variants: [base], quantity: y, strouhal: 2.0}
  # the lateral VIV lift at O_v also rolls the vehicle (payload below O_v; the roll mode is
  # near the VIV frequency), so y_e vibrates MORE than y: checked as transmission
  - {name: transmitted, variants: [base], quantity: y_e, leader: y, min_ratio: 1.0}
  - {name: follows, variants: [base], quantity: z_e, leader: z, rtol: 0.01}
