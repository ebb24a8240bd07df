# Fig. 7b (docs/MODEL.md §8): decoupled UVMS in a sway current V; vortex-induced lift along k.
# St = 2.0 as in Table I (paper reproduction). With St = 2 the VIV displacement amplitude is
# inertia-limited and nearly independent of V (docs/MODEL.md §5.6): the paper's "vibrations
# increase with V" holds for the VIV velocity (and force), which is what is checked; the
# displacement amplitudes are reported in the numbers of the viv_oscillation check.
name: fig7b
figure: 7b
title: "Fig. 7b: sea current along j (V = 0, 0.03, 0.05 m/s), VIV along k, coupling neglected"
claim: >
  A current along the j-axis moves the vehicle along j (drag) and makes it oscillate along k
  (vortex-induced vibration); the vibrations increase with V and are transmitted to the end
  effector along k.
note: >
  The VIV frequency and the inertia-limited amplitude match the estimates of docs/MODEL.md
  §5.6. 'The vibrations increase with V' holds for the VIV velocity w (drawn) but not for the
  plotted displacement z, whose amplitude does not depend on V.
preset: paper
overrides:
  coupling: none
duration: 60.0
output_rate: 20.0
variants:
  - {name: V=0, style: dashed, label: "V = 0"}
  - {name: V=0.03, style: dashdot, label: "V = 0.03 m/s", inputs: {current_y: 0.03}}
  - {name: V=0.05, style: solid, label: "V = 0.05 m/s", inputs: {current_y: 0.05}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e, w]
check:
  - {name: stat_order, stat: final, quantities: [y], order: [V=0, V=0.03, V=0.05]}
  - {name: monotonic, variants: [V=0.03, V=0.05], quantity: y}
  # frequency 2 St U_perp / D from the measured relative speed with Table I's St = 2.0, and the
  # inertia-limited amplitude rho C_l D^3 L / (8 pi^2 St^2 m_eff) (docs/MODEL.md §5.6)
  - {name: viv_frequency, variants: [V=0.03, V=0.05], quantity: z, strouhal: 2.0}
  # the paper's "vibrations increase with V" on the plotted displacement: the inertia-limited
  # amplitude does not depend on the current speed
  - {name: stat_order, stat: ptp_detrended, quantities: [z], order: [V=0.03, V=0.05],
     min_ratio: 1.1, expect: fail,
     because: "the free hull has no heave stiffness: the VIV displacement amplitude is inertia-limited and
       independent of the current speed; the VIV velocity grows with it"}
  - {name: stat_order, stat: ptp, quantities: [w], order: [V=0, V=0.03, V=0.05]}
  - {name: transmitted, variants: [V=0.03, V=0.05], quantity: z_e, leader: z}
