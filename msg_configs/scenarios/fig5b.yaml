# Fig. 5b (docs/MODEL.md §8): fixed-base arm, hysteretic joints (K = 0.02, c_j = 0.2) with and
# without the motor friction of eqs 21-23, against rigid joints (no friction).
name: fig5b
figure: 5b
title: "Fig. 5b: fixed base, hysteretic joints (K = 0.02, c_j = 0.2) with and without friction"
claim: >
  Including the joint friction reduces the amplitudes of the end-effector oscillations and
  increases the deviation of the response from that of rigid joints
  (tau_beta1 = tau_beta2 = 0.01 sin 0.5t N m).
note: >
  The effect is modest at Table I's lambda = 0.5 s/rad (peak-to-peak 4 % lower in x_e, 10 % in
  z_e); the paper's 'significantly' needs a sharp sigmoid (lambda about 100).
preset: paper
overrides:
  coupling: fixed_base
  joint: hysteretic
  k_l: 0.02
  c_j: 0.2
inputs:
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
  tau_beta2: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 60.0
output_rate: 20.0
variants:
  - {name: rigid, style: dashed, label: "rigid", overrides: {joint: rigid, friction: false}}
  - {name: no_friction, style: dashdot, label: "hysteretic, no friction", overrides: {friction: false}}
  - {name: friction, style: solid, label: "hysteretic + friction", overrides: {friction: true}}
plot:
  quantities: [x_e, z_e]
  hysteresis: true
check:
  - {name: stat_order, stat: ptp, quantities: [x_e, z_e], order: [friction, no_friction]}
  - {name: deviation_order, reference: rigid, order: [no_friction, friction]}
