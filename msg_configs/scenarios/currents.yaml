# Sea currents that change (docs/MODEL.md §3.4-§3.6): the UVMS (full coupling, default preset)
# released with the water in a uniform current, a seeded Gauss-Markov current and a sheared
# depth profile, all with 0.1 m/s along i at the hull (mean). Not a figure of the paper.
name: currents
figure: currents
title: "Currents: uniform, Gauss-Markov (seed 1) and sheared, 0.1 m/s at the hull"
claim: >
  A neutral vehicle is carried by the water it is in, whatever the current does: its mean
  drift equals the water's at the hull in a uniform, a Gauss-Markov and a sheared current. In
  the sheared current the arm, in slower water below the hull, trails behind.
preset: default
overrides:
  viv_hull: false
  position0: [0.0, 0.0, -1.0]
# released moving with the mean water, 0.1 m/s along i
initial: {twist: [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]}
duration: 60.0
output_rate: 10.0
variants:
  - {name: uniform, style: dashed, label: "uniform 0.1 m/s",
     overrides: {current: [0.1, 0.0, 0.0]}}
  - name: gauss_markov
    style: solid
    label: "Gauss-Markov (sigma 0.03 m/s, 0.3 rad, tau 10 s)"
    overrides: {current_model: gauss_markov, current: [0.1, 0.0, 0.0], current_seed: 1,
                current_gm_sigma_speed: 0.03, current_gm_sigma_direction: 0.3,
                current_gm_tau: 10.0}
  - {name: shear, style: dashdot, label: "sheared 0.1 m/s/m (0.1 m/s at the hull)",
     overrides: {current_model: profile, current_profile: currents/shear.csv}}
plot:
  quantities: [x, y, z, psi, alpha1, alpha2, x_e, y_e, z_e]
check:
  # the Gauss-Markov run lags by 9 %: its cross-flow turns the finless hull (Munk moment)
  - {name: drifts_with_water, variants: [uniform, gauss_markov, shear], rtol: 0.15}
  - {name: arm_trails_in_shear, variant: shear, reference: uniform, quantity: alpha1,
     min_change: 1.0e-3}
