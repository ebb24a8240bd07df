# Fig. 10 (docs/MODEL.md §8): the paper's k_m coupling (mode km) of vehicle pitch and link 1,
# arm driven by tau_beta = 0.01 sin 0.5t [R]; k_m = 0 is the uncoupled response.
name: fig10
figure: "10"
title: "Fig. 10: arm motion with the k_m pitch coupling (k_m = 0, 0.005, 0.01, 0.02 N m/rad)"
claim: >
  Increasing the coupling coefficient k_m accentuates the transmission of motion from the
  manipulator to the vehicle (pitch), which also makes the end effector deviate from the
  uncoupled response.
note: >
  The pitch follows link 1 with the gain of the paper's spring. The EE
  deviation, though, comes from the same spring acting on link 1 (about 0.1 m); the vehicle's
  pitch contributes only 0.3 mm of it.
preset: paper
overrides:
  coupling: km
inputs:
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
  tau_beta2: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 60.0
output_rate: 20.0
variants:
  - {name: k_m=0, style: solid, label: "no coupling (k_m = 0)", overrides: {k_m: 0.0}}
  - {name: k_m=0.005, style: dashdot, label: "k_m = 0.005", overrides: {k_m: 0.005}}
  - {name: k_m=0.01, style: dashed, label: "k_m = 0.01", overrides: {k_m: 0.01}}
  - {name: k_m=0.02, style: dotted, label: "k_m = 0.02", overrides: {k_m: 0.02}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stat_order, stat: rms, quantities: [theta],
     order: [k_m=0, k_m=0.005, k_m=0.01, k_m=0.02]}
  - {name: deviation_order, reference: k_m=0, order: [k_m=0.005, k_m=0.01, k_m=0.02],
     quantities: [x_e, y_e, z_e]}
  # the pitch follows link 1 with the gain k_m / |K_theta + k_m - I_theta omega^2| of the pitch
  # mode driven at omega = 0.5 rad/s; K_theta =
  # m_v g (z_b - z_g) = 53.97 x 9.81 x 0.015 N m/rad (Table I). A reversed reaction torque
  # or a stiffer pitch fail it.
  - {name: pitch_coupling, variant: k_m=0.02, reference: k_m=0, stiffness: 7.942,
     omega: 0.5, rtol: 0.3}
  - {name: pitch_coupling, variant: k_m=0.005, reference: k_m=0, stiffness: 7.942,
     omega: 0.5, rtol: 0.3}
