# Fig. 13b (docs/MODEL.md §8): heave force with and without hydrodynamics (hydrostatics kept).
name: fig13b
figure: 13b
title: "Fig. 13b: heave force f_w = 1 N, hydrodynamic forces on vs off"
claim: >
  Without hydrodynamic forces the end effector moves only along k; with them vortex-induced
  vibrations appear along j and are transmitted to the end effector, and heave is
  drag-limited.
preset: paper
overrides:
  coupling: none
inputs:
  f_w: 1.0
duration: 60.0
output_rate: 20.0
variants:
  - {name: hydro_on, style: solid, label: "in water (hydrodynamics on)", overrides: {hydrodynamics: true}}
  - {name: hydro_off, style: dashed, label: "hydrodynamics off", overrides: {hydrodynamics: false}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stays, variants: [hydro_off], quantities: [y_e, y], tol: 0.0}
  # free acceleration (no added mass, no drag) vs drag-limited heave: the ratio grows with t
  # (x4.3 at 30 s, x7.6 at 60 s)
  - {name: stat_order, stat: change, quantities: [z_e], order: [hydro_on, hydro_off],
     min_ratio: 3.0}
  - {name: changes, variants: [hydro_on], quantities: [y_e], min_change: 1.0e-4}
  - {name: viv_frequency, variants: [hydro_on], quantity: y, strouhal: 2.0}
  - {name: transmitted, variants: [hydro_on], quantity: y_e, leader: y, min_ratio: 1.0}
  - {name: terminal_speed, variant: hydro_on, axis: w, force: 1.0, rtol: 0.01}
