# An outside tester's extreme noise map (round 4): fixes of R = 1e-12 in a beacon, 1e+12 elsewhere, 24 orders
# apart, both within the documented limits.
name: extreme_noise
description: a beacon with R = 1e-12 in a map whose default is 1e+12
workspace: {bounds: [[0, 100], [0, 20]]}
system:
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.5, 0], [0, 0.5], [1, 0], [0, 1]]
  C: {identity: 4}
  Q: {diag: [1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8]}
  dt: 1.0
  position: [0, 1]
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {identity: 4}, R: {identity: 2}}
measurement_noise:
  default: {diag: [1.0e+12, 1.0e+12, 1.0e+12, 1.0e+12]}
  regions:
    - {region: beacon, R: {diag: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}}
regions:
  beacon: {box: [[-10, 110], [11.5, 40]]}
  o: {box: [[0, 100], [0, 8.3]]}
  goal: {box: [[80, 100], [5, 19.9]]}
propositions:
  o: {region: o, probability: 0.95}
  goal: {region: goal, probability: 0.95}
initial_belief:
  mean: [5, 10, 0, 0]
  covariance: {diag: [1.0, 1.0, 1.0e-8, 1.0e-8]}
formulas:
  reach: G !o & F goal
default_formula: reach
