# Fig. 12 (docs/MODEL.md §8): every vehicle input at once plus the arm drive, k_m = 0 vs 0.1 [R].
name: fig12
figure: "12"
title: "Fig. 12: f = (1, 1, 1) N, tau = (1, 1, 1) N m, tau_beta = 0.01 sin 0.5t; k_m = 0 vs 0.1"
claim: >
  For the complete UVMS operation (all vehicle motions and the manipulator driven) the
  responses with (k_m = 0.1) and without coupling differ, mainly in x_e and z_e.
note: >
  'Mainly in x_e and z_e' holds in the vehicle frame; in the world frame the yaw torque (3.4
  turns in 60 s) spreads the difference over x_e and y_e alike. The k_m reaction torque on the
  vehicle is too small to test here (Fig 10 tests it).
preset: paper
overrides:
  coupling: km
inputs:
  f_u: 1.0
  f_v: 1.0
  f_w: 1.0
  tau_p: 1.0
  tau_q: 1.0
  tau_r: 1.0
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
  tau_beta2: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 60.0
output_rate: 20.0
variants:
  - {name: k_m=0, style: dashed, label: "no coupling", overrides: {k_m: 0.0}}
  - {name: k_m=0.1, style: solid, label: "k_m = 0.1", overrides: {k_m: 0.1}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e, x_eb, y_eb, z_eb]
check:
  # The k_m spring acts in the vehicle's pitch plane (x_v-z_v): the EE difference is in the
  # body-frame x and z of the EE (x_eb, z_eb), while the vehicle's own position differs by
  # < 1 mm. In WORLD coordinates the yaw torque (3.4 turns in 60 s) rotates that difference
  # into x_e and y_e alike, so "mainly x_e and z_e" holds in the vehicle frame only.
  - {name: differ_mainly_in, a: k_m=0.1, b: k_m=0, main: [x_e, z_e, y_e], others: [x, y, z],
     min_rms: 1.0e-2}
  # (y_eb is identically 0 for the planar arm: it is no comparison and is not listed)
  - {name: differ_mainly_in, a: k_m=0.1, b: k_m=0, main: [x_eb, z_eb], others: [x, y, z],
     min_rms: 1.0e-2}
