# Fig. 13a (docs/MODEL.md §8): pitch torque with and without hydrodynamics. "Off" [R] removes added
# mass, linear damping, drag and VIV but keeps hydrostatics (a literal "in air" is free fall).
name: fig13a
figure: 13a
title: "Fig. 13a: pitch torque tau_q = 1 N m, hydrodynamic forces on vs off"
claim: >
  Without the hydrodynamic forces the pitch motion of the vehicle and the motion of the end
  effector are larger than with them.
note: >
  Checked on theta and x_e; z_e is second order in the pitch and mixed with the heave, and is
  not larger without hydrodynamics (0.0426 vs 0.0432 m).
preset: paper
overrides:
  coupling: none
inputs:
  tau_q: 1.0
duration: 60.0
output_rate: 20.0
variants:
  - {name: hydro_on, style: solid, label: "in water (hydrodynamics on)", overrides: {hydrodynamics: true}}
  - {name: hydro_off, style: dashed, label: "hydrodynamics off", overrides: {hydrodynamics: false}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stat_order, stat: max, quantities: [theta], order: [hydro_on, hydro_off]}
  # x_e is the first-order EE effect of pitch (0.525 m lever); z_e is second order and mixed
  # with the vehicle's heave, so it is reported, not checked
  - {name: stat_order, stat: ptp, quantities: [x_e], order: [hydro_on, hydro_off]}
  - {name: no_decay, variant: hydro_off, quantity: theta, min_ratio: 0.9}
