# Fig. 6 (docs/MODEL.md §8): fixed-base arm, the three joint models side by side.
name: fig6
figure: "6"
title: "Fig. 6: fixed base, rigid vs torsional (k_l = 0.6) vs hysteretic + friction (K = 0.02)"
claim: >
  The response with flexible joints modelled with hysteresis and dynamic friction is
  significantly different from those of rigid joints and torsional-spring joints
  (tau_beta1 = tau_beta2 = 0.01 sin 0.5t N m).
note: >
  The paper compares hysteresis at K = 0.02 with torsion at K = 0.6; most of that difference
  is the stiffness. At equal K, c_j and friction the hysteresis changes the response by about
  10 % of the flexible joint's deviation from rigid (checked, at least 5 %).
preset: paper
overrides:
  coupling: fixed_base
inputs:
  tau_beta1: {type: sine, amplitude: 0.01, omega: 0.5}
  tau_beta2: {type: sine, amplitude: 0.01, omega: 0.5}
duration: 60.0
output_rate: 20.0
variants:
  - {name: rigid, style: dashed, label: "rigid", overrides: {joint: rigid, friction: false}}
  - {name: torsional, style: dashdot, label: "torsional, k_l = 0.6",
     overrides: {joint: torsional, k_l: 0.6, c_j: 0.0, friction: false}}
  - {name: hysteretic, style: solid, label: "hysteretic + friction, K = 0.02",
     overrides: {joint: hysteretic, k_l: 0.02, c_j: 0.2, friction: true}}
  # the same joint without the hysteresis: torsional at the same K, c_j and friction
  - {name: torsional_same, style: dotted, label: "torsional + friction, k_l = 0.02",
     overrides: {joint: torsional, k_l: 0.02, c_j: 0.2, friction: true}}
plot:
  quantities: [x_e, z_e]
check:
  - {name: deviation_order, reference: rigid, order: [torsional, hysteretic], min_ratio: 10.0}
  # at equal K, c_j and friction the hysteresis itself must change the response
  - {name: deviation_ratio, a: hysteretic, b: torsional_same, reference: rigid, min_ratio: 0.05}
