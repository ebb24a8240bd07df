# Fig. 5a (docs/MODEL.md §8): fixed-base arm, hysteretic joints without friction, c_j varied.
# K = k_l = 0.02 N m/rad [R, docs/MODEL.md §4.3: with K = 0.6 the joint mode is never excited and
# c_j hardly changes anything].
name: fig5a
figure: 5a
title: "Fig. 5a: fixed base, hysteretic joints (K = 0.02 N m/rad), joint damping c_j varied"
claim: >
  With hysteretic joints the end effector deviates from the rigid-joint response; the joint
  damping c_j changes the response (tau_beta1 = tau_beta2 = 0.01 sin 0.5t N m, no friction).
  Checked: the RMS deviation from rigid is positive and decreases monotonically with c_j, and
  so does the Gamma-delta loop area.
note: >
  Reproduces with K = 0.02 N m/rad. At Table I's K = 0.6 the joint mode is never excited and
  c_j changes the deviation by about 1 %, which the x1.3 margin rejects.
preset: paper
overrides:
  coupling: fixed_base
  joint: hysteretic
  k_l: 0.02
  friction: false
inputs:
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
  tau_beta2: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 60.0
output_rate: 20.0
variants:
  - {name: rigid, style: dashed, label: "rigid", overrides: {joint: rigid}}
  - {name: c_j=0.01, style: dotted, label: "hysteretic, c_j = 0.01", overrides: {c_j: 0.01}}
  - {name: c_j=0.1, style: dashdot, label: "hysteretic, c_j = 0.1", overrides: {c_j: 0.1}}
  - {name: c_j=0.2, style: solid, label: "hysteretic, c_j = 0.2", overrides: {c_j: 0.2}}
plot:
  quantities: [x_e, z_e]
  hysteresis: true
check:
  # each step of c_j changes the response by at least 30 %: at K = 0.6 the steps are 1 %
  - {name: deviation_order, reference: rigid, order: [c_j=0.2, c_j=0.1, c_j=0.01],
     min_ratio: 1.3}
  - {name: loop_area_order, order: [c_j=0.2, c_j=0.1, c_j=0.01], omega: 0.5, joint: 1,
     periods: 2.0}
  # the loops are dissipating hysteresis loops, not a line (sigma = 1) nor an
  # energy-generating loop (the |z| form of eq 19)
  - {name: hysteresis_loop, variants: [c_j=0.2, c_j=0.1, c_j=0.01], omega: 0.5, joint: 1,
     periods: 2.0, min_fill: 0.05}
