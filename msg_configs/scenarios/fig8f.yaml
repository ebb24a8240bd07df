# Fig. 8f (docs/MODEL.md §8): decoupled UVMS, yaw torque tau_r = 1 N m.
# The paper says the end effector moves "along i only"; correct forward kinematics cannot
# give that (for small psi, dy_e = s_u psi is first order). Checked instead: x_e and y_e trace
# a circle of radius s_u about the vehicle centre while psi grows without bound.
name: fig8f
figure: 8f
title: "Fig. 8f: yaw torque tau_r = 1 N m, coupling neglected"
claim: >
  A yaw torque tau_r = 1 N m rotates the vehicle about k without bound (no restoring moment);
  the end effector (x_e, y_e) traces a circle of radius s_u = 0.25 m (the paper's "along i
  only" is kinematically impossible and is not tested).
note: >
  The paper's 'along i only' is kinematically impossible; the check tests the circle of radius
  s_u instead.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  tau_r: 1.0
variants:
  - {name: base, label: "tau_r = 1 N m"}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  # radius within 2 %: the spinning payload pitches the vehicle by ~4 mrad (centrifugal),
  # which shifts the EE 0.525 m below O_v horizontally by ~2 mm
  - {name: circle, variant: base, rtol: 0.02, min_turns: 1.0}
