# An outside tester's corridor (round 4): an obstacle below the start, a beacon with near-exact fixes above it,
# and a very lightly damped lateral controller (damping about 0.04): runs that drift into the beacon get a fix
# the plan did not count on, and the controller's reaction swings them across the nominal into the obstacle.
name: overshoot_corridor
description: corridor between an obstacle and a beacon, lightly damped lateral loop
workspace: {bounds: [[0, 40], [0, 20]]}
system:
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.5, 0], [0, 0.5], [1, 0], [0, 1]]
  C: {identity: 4}
  Q: {diag: [1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8]}
  dt: 1.0
  position: [0, 1]
  state_bounds: [null, null, [-2, 2], [-0.05, 0.05]]
  control_bounds: [[-1, 1], [-0.05, 0.05]]
controller:
  K: [[0.3, 0, 0.8, 0], [0, 0.568, 0, 0.344]]
measurement_noise:
  default: {diag: [10000.0, 10000.0, 10000.0, 10000.0]}
  regions:
    - {region: beacon, R: {diag: [0.0001, 0.0001, 0.0001, 0.0001]}}
regions:
  beacon: {box: [[-10, 50], [11.5, 40]]}
  o: {box: [[0, 40], [0, 8.3]]}
  goal: {box: [[25, 40], [5, 19.9]]}
propositions:
  o: {region: o, probability: 0.95}
  goal: {region: goal, probability: 0.95}
initial_belief:
  mean: [5, 10, 0, 0]
  covariance: {diag: [1.0, 1.0, 1.0e-8, 1.0e-8]}
formulas:
  reach: G !o & F goal
default_formula: reach
