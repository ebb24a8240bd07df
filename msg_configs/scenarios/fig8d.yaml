# Fig. 8d (docs/MODEL.md §8): decoupled UVMS, roll torque tau_p = 1 N m.
#
# [R] This figure keeps the hull added-mass Coriolis terms C_A (hull_added_mass_coriolis:
# true). With them dropped, as the paper preset does for every figure, the missing term
# omega x (M_A v) (roll rate p times the sway added momentum, 54 p v) moves the rolling vehicle
# down by 0.36 m in 60 s, which then dominates z_e; it is not physics. Without surge there is no
# Munk instability to avoid here. The paper-preset run is drawn for comparison (variant
# hull_CA_off) but not checked.
name: fig8d
figure: 8d
title: "Fig. 8d: roll torque tau_p = 1 N m, coupling neglected"
claim: >
  A roll torque tau_p = 1 N m rotates the vehicle about i (phi oscillates about the static
  angle asin(tau/(W z_b)) and settles slowly); the end effector moves along j and k, x_e is
  nearly constant.
note: >
  Checked with the hull added-mass Coriolis terms on; the paper preset (drawn dashed) drops
  them, and then the rolling vehicle sinks by 0.36 m in 60 s, an artefact.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  tau_p: 1.0
variants:
  - {name: base, style: solid, label: "tau_p = 1 N m (hull C_A on)",
     overrides: {hull_added_mass_coriolis: true}}
  - {name: hull_CA_off, style: dashed, label: "paper preset (hull C_A off)"}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: static_angle, variant: base, quantity: phi, torque: 1.0, rtol: 0.05}
  - {name: changes, variants: [base], quantities: [y_e, z_e], min_change: 1.0e-3}
  - {name: stays, variants: [base], quantities: [x_e], relative: [y_e], tol: 0.05}
