# Fig. 8a (docs/MODEL.md §8): decoupled UVMS, surge force f_u = 1 N (hull added-mass Coriolis off).
# "Nothing else changes" holds to 0.1 % of the surge distance: the frozen arm payload below
# O_v pitches the vehicle by up to 4.5 mrad while it accelerates, which moves z by ~9 mm, and
# that heave velocity in turn gives a VIV lift along j of order 1e-5 m.
name: fig8a
figure: 8a
title: "Fig. 8a: surge force f_u = 1 N, coupling neglected"
claim: >
  A surge force f_u = 1 N translates the vehicle along the i-axis and, consequently, the end
  effector along i (x_e); nothing else changes. The surge speed tends to the terminal speed
  where drag balances 1 N.
note: >
  Nothing leaves the plane of symmetry beyond 1e-4 m, but z and z_e move by 9 mm and theta by
  4.5 mrad while the vehicle accelerates (the payload below O_v): 'nothing else changes' does
  not hold within 1e-4.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
inputs:
  f_u: 1.0
variants:
  - {name: base, label: "f_u = 1 N"}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  # out of the plane of symmetry only the VIV lift of the pitch-induced heave acts (5e-5 m)
  - {name: bounded, variants: [base], quantities: [y, phi, psi, y_e], limit: 1.0e-4}
  - {name: bounded, variants: [base], quantities: [z, theta, z_e], limit: 1.0e-4, expect: fail,
     because: "the frozen arm payload below O_v pitches the accelerating vehicle by 4.5 mrad,
       which heaves it by 9 mm: the surge is not the only motion"}
  - {name: follows, variants: [base], quantity: x_e, leader: x, rtol: 1.0e-3}
  - {name: terminal_speed, variant: base, axis: u, force: 1.0, rtol: 0.01}
