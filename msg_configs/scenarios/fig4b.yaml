# Fig. 4b (docs/MODEL.md §8): fixed-base arm, torsional joints k_l = 0.6, gear ratio N in {1, 10, 50}.
#
# The claim "torque transmitted increases with N" depends on where the viscous damping c_beta
# of Table I acts. Shipped setting [R]: c_beta = 0.02 N m s/rad is the drive damping seen at
# the LINK, i.e. c_beta / N^2 on the motor shaft, so every N has the same link-side damping
# and the gear only changes the torque amplification and the reflected rotor inertia N^2 J_a.
# Then the claim holds. The hidden variants *_shaft keep c_beta = 0.02 on the motor shaft,
# reflected as N^2 c_beta (2 N m s/rad at N = 10): the drive is then damped so hard that the
# transmitted torque DROPS from N = 1 to N = 10 (checked below, docs/SCENARIOS.md, "Fig 4b: where the motor damping acts").
# The amplification check compares the transmitted torque with N tau_beta: the paper-literal
# gearing (gear: paper, eq 16 without 1/N) keeps the N = 1 torque and fails it.
name: fig4b
figure: 4b
title: "Fig. 4b: fixed base, torsional joints k_l = 0.6 N m/rad, gear ratio N = 1, 10, 50"
claim: >
  As the gear ratio increases the response becomes stiffer, manifested in an increase of the
  torque transmitted from the motors to the links (tau_beta1 = tau_beta2 = 0.1 N m).
note: >
  Reproduces with c_beta = 0.02 N m s/rad read as damping seen at the link (c_beta / N^2 on
  the motor shaft). With c_beta on the motor shaft (reflected as N^2 c_beta) the transmitted
  torque falls with N; with the paper-literal gearing of eq 16 it stays at the N = 1 level
  (docs/SCENARIOS.md).
preset: paper
overrides:
  coupling: fixed_base
  joint: torsional
  k_l: 0.6
  c_j: 0.0
  friction: false
inputs:
  tau_beta1: 0.1
  tau_beta2: 0.1
duration: 30.0
output_rate: 20.0
variants:
  - {name: N=1, style: dashed, label: "N = 1", overrides: {N: 1.0, c_beta: [0.02, 0.02]}}
  - {name: N=10, style: dotted, label: "N = 10", overrides: {N: 10.0, c_beta: [2.0e-4, 2.0e-4]}}
  - {name: N=50, style: solid, label: "N = 50", overrides: {N: 50.0, c_beta: [8.0e-6, 8.0e-6]}}
  - {name: N=1_shaft, label: "N = 1, c_beta on the shaft", plot: false, overrides: {N: 1.0}}
  - {name: N=10_shaft, label: "N = 10, c_beta on the shaft", plot: false, overrides: {N: 10.0}}
plot:
  quantities: [x_e, z_e, tau_joint1, tau_joint2]
  separate: [x_e, z_e]     # one panel per gear ratio: overlaid, the fast N = 50 motion hides the rest
check:
  - {name: stat_order, stat: rms, quantities: [tau_joint1, tau_joint2], order: [N=1, N=10],
     min_ratio: 5.0}
  - {name: amplification, variants: [N=10, N=50], quantities: [tau_joint1, tau_joint2],
     channels: [tau_beta1, tau_beta2], rtol: 0.25}
  - {name: stat_order, stat: rms, quantities: [tau_joint1, tau_joint2],
     order: [N=10_shaft, N=1_shaft]}
