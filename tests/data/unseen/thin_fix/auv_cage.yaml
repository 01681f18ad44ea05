# Inspection AUV at a fish farm (3D double integrator, dt = 1 s, LQR from diagonal weights). Position is
# dead reckoned on a DVL (velocity 5 cm/s) and a depth sensor (0.1 m); horizontal fixes come only from a
# pair of seabed LBL transponders whose baseline runs north-south at x = 14: the geometry is good only
# within 1.1 m of the baseline's vertical plane and below 6 m depth (region lbl, a 2.2 m thick slab,
# about 5 arriving std). The task is a return trip: leave the garage, enter the net pen through the
# 1.2 m x 2 m service hatch in its 1 m thick frame, inspect the feed valve, and come back out through
# the same hatch to the garage. Dead reckoning reaches the hatch with about 0.45 m, too much for the
# hatch at 0.9 (about 0.35 m), so the AUV must stop in the LBL slab first; the return leg has to pass
# the hatch again on what is left of that fix.
name: auv_cage
description: >-
  3D double integrator, return trip garage -> valve -> garage through a 1.2 m hatch in a net pen (0.9);
  good horizontal fixes only in a 2.2 m LBL slab.
workspace:
  bounds: [[0, 40], [0, 20], [-20, 0]]
system:
  A: [[1, 0, 0, 1, 0, 0], [0, 1, 0, 0, 1, 0], [0, 0, 1, 0, 0, 1],
      [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
  B: [[0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
  C: {identity: 6}
  Q: {diag: [0.0015, 0.0015, 0.001, 0.0003, 0.0003, 0.0003]}
  dt: 1.0
  position: [0, 1, 2]
  state_bounds: [null, null, null, [-1.0, 1.0], [-1.0, 1.0], [-0.5, 0.5]]
  control_bounds: [[-0.3, 0.3], [-0.3, 0.3], [-0.3, 0.3]]
controller:
  lqr: {Q: {diag: [1, 1, 1, 1, 1, 1]}, R: {identity: 3}}
measurement_noise:
  default: {diag: [25.0, 25.0, 0.01, 0.0025, 0.0025, 0.0025]}
  regions:
    - {region: lbl, R: {diag: [0.01, 0.01, 0.01, 0.0025, 0.0025, 0.0025]}}
regions:
  lbl: {box: [[12.9, 15.1], [2.0, 18.0], [-20.0, -6.0]]}
  pen:
    union:
      - {box: [[20.0, 21.0], [0.0, 9.4], [-20.0, 0.0]]}
      - {box: [[20.0, 21.0], [10.6, 20.0], [-20.0, 0.0]]}
      - {box: [[20.0, 21.0], [9.4, 10.6], [-20.0, -11.0]]}
      - {box: [[20.0, 21.0], [9.4, 10.6], [-9.0, 0.0]]}
  valve: {box: [[24.0, 27.0], [8.5, 11.5], [-11.5, -8.5]]}
  garage: {box: [[1.0, 5.0], [8.0, 12.0], [-12.0, -8.0]]}
propositions:
  pen: {region: pen, probability: 0.9}
  valve: {region: valve, probability: 0.9}
  garage: {region: garage, probability: 0.9}
initial_belief:
  mean: [3.0, 10.0, -10.0, 0, 0, 0]
  covariance: {diag: [0.16, 0.16, 0.01, 0.0001, 0.0001, 0.0001]}
formulas:
  inspect_return: G !pen & F (valve & F garage)
default_formula: inspect_return
planner:
  steer_lookahead: 2.0     # cruise near 0.8 m/s (the derived look-ahead gives 0.35 m/s)
