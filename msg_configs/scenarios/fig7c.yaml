# Fig. 7c (docs/MODEL.md §8): decoupled UVMS in a heave current W; vortex-induced lift along j.
# St = 2.0 (Table I); see fig7b.yaml for the amplitude remark.
name: fig7c
figure: 7c
title: "Fig. 7c: sea current along k (W = 0, 0.03, 0.05 m/s), VIV along j, coupling neglected"
claim: >
  A current along the k-axis moves the vehicle along k and makes it oscillate along j
  (vortex-induced vibration); the vibrations are transmitted to the end effector along j.
note: >
  As Fig 7b: the VIV velocity v grows with W, the displacement amplitude of y does not.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
variants:
  - {name: W=0, style: dashed, label: "W = 0"}
  - {name: W=0.03, style: dashdot, label: "W = 0.03 m/s", inputs: {current_z: 0.03}}
  - {name: W=0.05, style: solid, label: "W = 0.05 m/s", inputs: {current_z: 0.05}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e, v]
check:
  - {name: stat_order, stat: final, quantities: [z], order: [W=0, W=0.03, W=0.05]}
  - {name: monotonic, variants: [W=0.03, W=0.05], quantity: z}
  # frequency 2 St U_perp / D from the measured relative speed with Table I's St = 2.0, and the
  # inertia-limited amplitude rho C_l D^3 L / (8 pi^2 St^2 m_eff) (docs/MODEL.md §5.6)
  - {name: viv_frequency, variants: [W=0.03, W=0.05], quantity: y, strouhal: 2.0}
  # the paper's "vibrations increase with V" on the plotted displacement: the inertia-limited
  # amplitude does not depend on the current speed
  - {name: stat_order, stat: ptp_detrended, quantities: [y], order: [W=0.03, W=0.05],
     min_ratio: 1.1, expect: fail,
     because: "the free hull has no sway stiffness: the VIV displacement amplitude is inertia-limited and
       independent of the current speed; the VIV velocity grows with it"}
  - {name: stat_order, stat: ptp, quantities: [v], order: [W=0, W=0.03, W=0.05]}
  - {name: transmitted, variants: [W=0.03, W=0.05], quantity: y_e, leader: y}
