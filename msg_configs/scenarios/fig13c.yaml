# Fig. 13c (docs/MODEL.md §8): pitch torque and heave force together, hydrodynamics on vs off.
name: fig13c
figure: 13c
title: "Fig. 13c: tau_q = 1 N m and f_w = 1 N together, hydrodynamic forces on vs off"
claim: >
  For simultaneous pitch and heave motions the responses in water and without hydrodynamic
  forces differ as in Figs 13a and 13b: larger pitch and faster heave without them, VIV along
  j with them.
preset: paper
overrides:
  coupling: none
inputs:
  tau_q: 1.0
  f_w: 1.0
duration: 60.0
output_rate: 20.0
variants:
  - {name: hydro_on, style: solid, label: "in water (hydrodynamics on)", overrides: {hydrodynamics: true}}
  - {name: hydro_off, style: dashed, label: "hydrodynamics off", overrides: {hydrodynamics: false}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stat_order, stat: max, quantities: [theta], order: [hydro_on, hydro_off]}
  - {name: stat_order, stat: change, quantities: [z], order: [hydro_on, hydro_off],
     min_ratio: 3.0}
  - {name: stays, variants: [hydro_off], quantities: [y_e, y], tol: 0.0}
  - {name: changes, variants: [hydro_on], quantities: [y_e], min_change: 1.0e-4}
