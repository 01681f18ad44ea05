# Orchard rover, unicycle linearized about driving east (heading 0) at v0 = 1 m/s: state (x, y, heading
# deviation th, speed v), controls (acceleration a, turn rate w), dt = 0.5 s:
#   x' = x + dt v,  y' = y + dt v0 th,  th' = th + dt w,  v' = v + dt a.
# (The lateral part assumes the rover keeps rolling near v0; heading is bounded to +-0.6 rad where the
# small-angle model holds.) Under the canopy GNSS is poor (5 m); a compass gives heading and the wheels
# speed. RTK fixes (5 cm) come only in the 2.7 m wide firebreak lane that crosses the orchard
# (x in [14.2, 16.9]), about 6 arriving std wide along the direction of travel. The task: drive
# down a 1.8 m aisle between two tree rows without touching them at 0.99 and stop at the sample
# tree (0.95). The aisle needs a lateral std near 0.35 m; dead reckoning brings about 0.47 m.
name: orchard_rtk
description: >-
  2D unicycle linearized about heading 0 (4 states), 1.8 m aisle at 0.99; good fixes only in a 2.7 m
  firebreak lane crossed on the way.
workspace:
  bounds: [[0, 40], [0, 20]]
system:
  A: [[1, 0, 0, 0.5], [0, 1, 0.5, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0, 0], [0, 0], [0, 0.5], [0.5, 0]]
  C: {identity: 4}
  Q: {diag: [0.002, 0.002, 0.0002, 0.0005]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-0.6, 0.6], [-1.0, 1.0]]
  control_bounds: [[-0.5, 0.5], [-0.5, 0.5]]
controller:
  lqr: {Q: {diag: [1, 1, 1, 1]}, R: {identity: 2}}
measurement_noise:
  default: {diag: [25.0, 25.0, 0.0025, 0.0025]}     # GNSS under canopy 5 m, compass 0.05 rad, wheels 0.05 m/s
  regions:
    - {region: lane, R: {diag: [0.0025, 0.0025, 0.0025, 0.0025]}}
regions:
  lane: {box: [[14.2, 16.9], [0.5, 19.5]]}
  trees:
    union:
      - {box: [[19.0, 27.0], [7.6, 9.1]]}
      - {box: [[19.0, 27.0], [10.9, 12.4]]}
  sample: {box: [[23.0, 26.0], [9.4, 10.6]]}
propositions:
  trees: {region: trees, probability: 0.99}
  sample: {region: sample, probability: 0.95}
initial_belief:
  mean: [2.0, 10.0, 0.0, 0.0]
  covariance: {diag: [0.16, 0.16, 0.0025, 0.0001]}
formulas:
  sample_tree: G !trees & F sample
default_formula: sample_tree
planner:
  steer_lookahead: 2.0     # cruise near 0.9 m/s instead of the derived 0.4 m/s
