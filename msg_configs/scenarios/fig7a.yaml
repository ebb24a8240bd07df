# Fig. 7a (docs/MODEL.md §8): decoupled UVMS (coupling none) in a surge current U; no VIV (axial
# flow). Arm joints [R]: hysteretic, K = 0.6, c_j = 0.2, friction on (inert in mode none).
name: fig7a
figure: 7a
title: "Fig. 7a: sea current along i (U = 0, 0.03, 0.05 m/s), coupling neglected"
claim: >
  Without current the vehicle and the manipulator remain stationary. A current along the
  i-axis moves the vehicle, and with it the end effector, only along the i-axis.
note: >
  Only x moves exactly: y, phi, psi stay 0, z stays below 1e-4 m, but the pitch reaches 3.3e-4
  rad (the drag at O_v against the payload below it), above the 1e-4 bound.
preset: paper
overrides:
  coupling: none
  viv_hull: false     # "the effect of the vortex-induced forces is minimal and ignored"
duration: 60.0
output_rate: 20.0
variants:
  - {name: U=0, style: dashed, label: "U = 0"}
  - {name: U=0.03, style: dashdot, label: "U = 0.03 m/s", inputs: {current_x: 0.03}}
  - {name: U=0.05, style: solid, label: "U = 0.05 m/s", inputs: {current_x: 0.05}}
plot:
  quantities: [x, y, z, phi, theta, psi, x_e, y_e, z_e]
check:
  - {name: stays, variants: [U=0], quantities: [x, y, z, phi, theta, psi, u, v, w, p, q, r,
                                                x_e, y_e, z_e], tol: 0.0}
  # symmetry: the flow is in the vehicle's plane of symmetry, nothing leaves it
  - {name: stays, variants: [U=0.03, U=0.05], quantities: [y, phi, psi, y_e], tol: 0.0}
  # heave and pitch stay ~0: the drag accelerates the vehicle at O_v while the frozen arm
  # payload hangs below it, which pitches the vehicle by a few 1e-4 rad
  - {name: bounded, variants: [U=0.03, U=0.05], quantities: [z], limit: 1.0e-4}
  - {name: bounded, variants: [U=0.03, U=0.05], quantities: [theta], limit: 1.0e-4,
     expect: fail,
     because: "the current's drag acts at O_v while the frozen arm payload hangs below it: the
       vehicle pitches by 3.3e-4 rad at U = 0.05 m/s, above the 1e-4 bound"}
  - {name: monotonic, variants: [U=0.03, U=0.05], quantity: x}
  - {name: follows, variants: [U=0.03, U=0.05], quantity: x_e, leader: x, rtol: 1.0e-3}
  - {name: approaches, variants: [U=0.03, U=0.05], quantity: u, channel: current_x,
     min_fraction: 0.4}
  # u(t) against the closed form of the drag-limited acceleration in the current
  - {name: current_closed_form, variants: [U=0.03, U=0.05], channel: current_x, rtol: 0.02}
