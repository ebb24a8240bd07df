# Fig. 4a (docs/MODEL.md §8): fixed-base arm, rigid joints vs torsional springs, N = 1.
name: fig4a
figure: 4a
title: "Fig. 4a: fixed base, rigid vs torsional joints (k_l = 0.02, 0.6 N m/rad), N = 1"
claim: >
  For the higher joint stiffness (k_l = 0.6 N m/rad) the end-effector response is close to
  that of rigid joints; for the lower stiffness (k_l = 0.02 N m/rad) it deviates strongly
  (tau_beta1 = tau_beta2 = 0.1 N m).
preset: paper
overrides:
  coupling: fixed_base
  friction: false      # the paper's torsional model (eqs 16-17) has no joint friction
  c_j: 0.0             # nor joint damping
inputs:
  tau_beta1: 0.1
  tau_beta2: 0.1
duration: 30.0
output_rate: 20.0
variants:
  - {name: rigid, style: dashed, label: "rigid", overrides: {joint: rigid}}
  - {name: k_l=0.02, style: dashdot, label: "torsional, k_l = 0.02", overrides: {joint: torsional, k_l: 0.02}}
  - {name: k_l=0.6, style: solid, label: "torsional, k_l = 0.6", overrides: {joint: torsional, k_l: 0.6}}
  # the same comparison with the geometric (heavy, 16,000 kg/m^3) links of Table I
  - {name: rigid_heavy, label: "rigid, heavy links", plot: false,
     overrides: {joint: rigid, link_buoyancy: geometric}}
  - {name: k_l=0.02_heavy, label: "k_l = 0.02, heavy links", plot: false,
     overrides: {joint: torsional, k_l: 0.02, link_buoyancy: geometric}}
  - {name: k_l=0.6_heavy, label: "k_l = 0.6, heavy links", plot: false,
     overrides: {joint: torsional, k_l: 0.6, link_buoyancy: geometric}}
plot:
  quantities: [x_e, z_e]
check:
  # at least x3: equal stiffnesses (or stiffnesses a factor 2 apart) fail
  - {name: deviation_order, reference: rigid, order: [k_l=0.6, k_l=0.02],
     quantities: [x_e, z_e], min_ratio: 3.0}
  - {name: deviation_order, reference: rigid_heavy, order: [k_l=0.6_heavy, k_l=0.02_heavy],
     quantities: [x_e, z_e], min_ratio: 3.0}
