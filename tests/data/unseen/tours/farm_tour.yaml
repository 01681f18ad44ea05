# Farm tour: a field robot on a 200 m x 120 m farm inspects five crop plots (w1..w5, 8 m x 8 m marker areas)
# and keeps away from the pond and the barn. It has GNSS only (position, no velocity measurement): a 10 m
# fix in the open field (a low-cost receiver, multipath off the barn and the tree lines), and an RTK fix of
# 0.1 m in a band along the farm track that crosses the field east-west, in line of sight of the RTK base at
# the farmhouse. The filter's spread settles at about 2.7 m away from the track, too coarse to be inside a
# plot with probability 0.9, so the tour must pick up RTK fixes on the track between plots. Dynamics in
# continuous time with a light rolling drag, discretized at dt = 1 s. Thresholds: 0.95 for the obstacles,
# 0.9 for the plots and home. Units: metres, seconds.
name: farm_tour
description: >-
  2D field robot (damped double integrator, 3 m/s) on a 200 m x 120 m farm with a pond and a barn; GNSS 10 m,
  RTK 0.1 m on the east-west farm track; inspect five plots, optionally return home.
workspace:
  bounds: [[0, 200], [0, 120]]
system:
  # state [px, py, vx, vy] (m, m/s), control [ax, ay] (m/s^2); continuous time, drag 0.05 1/s
  continuous: true
  A: [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -0.05, 0], [0, 0, 0, -0.05]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]        # GNSS: position only
  # uneven ground: continuous-time process noise intensity
  Q: {diag: [0.001, 0.001, 0.003, 0.003]}
  dt: 1.0
  position: [0, 1]
  # speed limit 3 m/s per axis; 0.5 m/s^2 per axis
  state_bounds: [null, null, [-3, 3], [-3, 3]]
  control_bounds: [[-0.5, 0.5], [-0.5, 0.5]]
controller:
  lqr: {Q: {diag: [0.5, 0.5, 2, 2]}, R: {identity: 2}}
measurement_noise:
  default: {diag: [100.0, 100.0]}         # plain GNSS: 10 m
  regions:
    - {region: rtk_track, R: {diag: [0.01, 0.01]}}   # RTK fix on the track: 0.1 m
regions:
  # the band along the farm track, 20 m wide across the whole field at y = 50..70, where the RTK corrections
  # come through (wide enough that a belief arriving with a 2.7 m spread is surely inside it)
  rtk_track: {box: [[0, 200], [50, 70]]}
  pond: {vertices: [[65, 30], [72, 18], [88, 18], [95, 30], [88, 42], [72, 42]]}
  barn: {box: [[140, 165], [80, 100]]}
  w1: {box: [[30, 38], [90, 98]]}        # north-west wheat plot
  w2: {box: [[50, 58], [10, 18]]}        # south plot, west of the pond
  w3: {box: [[100, 108], [92, 100]]}     # north plot
  w4: {box: [[170, 178], [20, 28]]}      # south-east plot
  w5: {box: [[178, 186], [100, 108]]}    # north-east plot, behind the barn
  home: {box: [[4, 14], [50, 60]]}       # the farmhouse yard on the west edge
propositions:
  pond: {region: pond, probability: 0.95}
  barn: {region: barn, probability: 0.95}
  w1: {region: w1, probability: 0.9}
  w2: {region: w2, probability: 0.9}
  w3: {region: w3, probability: 0.9}
  w4: {region: w4, probability: 0.9}
  w5: {region: w5, probability: 0.9}
  home: {region: home, probability: 0.9}
initial_belief:
  # parked in the farmhouse yard, at rest, known to 1 m
  mean: [9, 55, 0, 0]
  covariance: {diag: [1.0, 1.0, 0.01, 0.01]}
formulas:
  inspect: G !pond & G !barn & F w1 & F w2 & F w3 & F w4 & F w5
  # the same plots, the north-east one last, then back to the yard
  inspect_home: G !pond & G !barn & F w1 & F w2 & F w3 & F w4 & F (w5 & F home)
default_formula: inspect
