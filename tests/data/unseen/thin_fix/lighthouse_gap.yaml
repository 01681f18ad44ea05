# A boat must pass a 4 m gap in a breakwater and stop in the basin below it. GPS is poor everywhere
# (3 m std); the only fix is a lighthouse strip at the workspace's top edge, 8 m x 7 m, which the boat
# reaches with a position std of about 1.2 m: the strip is about 6 standard deviations wide, so under a
# fixed default gate (0.0025) the belief never counts on it.
name: lighthouse_gap
workspace: {bounds: [[0, 40], [0, 24]]}
system:
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [0.004, 0.004, 0.002, 0.002]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-1.5, 1.5], [-1.5, 1.5]]
  control_bounds: [[-1, 1], [-1, 1]]
controller: {lqr: {Q: {identity: 4}, R: {identity: 2}}}
measurement_noise:
  default: {diag: [9.0, 9.0]}
  regions:
    - {region: light, R: {diag: [0.02, 0.02]}}
regions:
  light: {box: [[16, 24], [17, 24]]}
  wall:
    union:
      - {box: [[0, 18], [14, 16]]}
      - {box: [[22, 40], [14, 16]]}
  dock: {box: [[15, 25], [8, 13]]}
propositions:
  wall: {region: wall, probability: 0.95}
  dock: {region: dock, probability: 0.95}
initial_belief:
  mean: [6, 21, 0, 0]
  covariance: {diag: [1.0, 1.0, 0.01, 0.01]}
formulas:
  reach: G !wall & F dock
planner:
  time_limit: 30
