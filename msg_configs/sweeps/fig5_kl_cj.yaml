# The Fig. 5a setting (fixed-base arm, hysteretic joints without friction, tau_beta1 =
# tau_beta2 = 0.01 sin 0.5t N m, 60 s): how far the end effector strays from the rigid-joint
# response over joint stiffness k_l and joint damping c_j (docs/SWEEPS.md, worked examples).
name: fig5_kl_cj
scenario: fig5a
variants: [rigid, c_j=0.2]     # run these two variants of the scenario
apply_to: [c_j=0.2]            # the sweep changes the hysteretic one; rigid is the reference
sweep:
  grid:
    k_l: {geomspace: [0.01, 0.6, 6]}    # N m/rad
    c_j: {geomspace: [0.01, 0.4, 5]}    # N m s/rad
metrics:
  - {name: ee_rms_dev, rms_deviation: [x_e, z_e], variant: c_j=0.2, reference: rigid}
  - {name: delta1_peak, stat: max_abs, quantity: delta1, variant: c_j=0.2}   # joint 1 deflection, rad
  - {name: tau_joint1_peak, stat: max_abs, quantity: tau_joint1, variant: c_j=0.2}
plots:
  - {metric: ee_rms_dev, x: k_l, y: c_j}
  - {metric: ee_rms_dev, x: k_l, log: [x, y]}
