# Monte-Carlo of the Fig. 8a drift (decoupled vehicle, surge force f_u = 1 N, 60 s) under
# uncertain drag: the cross-flow and axial drag coefficients each drawn uniformly within
# +-20 % of their paper values (docs/SWEEPS.md, worked examples).
name: fig8a_drag_mc
scenario: fig8a
seed: 2021
sweep:
  random:
    samples: 64
    parameters:
      C_d: {uniform: [0.8, 1.2], relative: true}
      C_d_axial: {uniform: [0.8, 1.2], relative: true}
metrics:
  - {name: x_final, stat: final, quantity: x}          # surge drift after 60 s, m
  - {name: u_final, stat: final, quantity: u}          # surge speed at 60 s, m/s
  - {name: z_max_change, stat: max_change, quantity: z}   # pitch-induced heave, m
plots:
  - {metric: x_final}
  - {metric: x_final, x: C_d_axial}
  - {metric: x_final, x: C_d}
  - {metric: u_final, x: C_d_axial}
