# A small reach-avoid problem for the demo and the tests: pass the gap in a wall and reach the goal.
# A beacon near the start gives good position measurements, so a belief that lingers there passes the
# gap with more margin.
name: corridor
description: >-
  2D reach-avoid: a double integrator starts near a beacon (good position fixes), must pass a 4 m gap in
  a wall and reach the goal box with probability 0.95, never touching the wall.
workspace:
  bounds: [[0, 20], [0, 20]]
system:
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  Q: {diag: [0.002, 0.002, 0.001, 0.001]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {identity: 4}, R: {identity: 2}}
measurement_noise:
  default: {diag: [4.0, 4.0, 0.01, 0.01]}
  regions:
    - {region: beacon, R: {diag: [0.05, 0.05, 0.01, 0.01]}}
regions:
  goal: {box: [[15, 19], [8, 12]]}
  beacon: {box: [[0, 6], [0, 6]]}
  wall:
    union:
      - {box: [[9, 11], [0, 8]]}
      - {box: [[9, 11], [12, 20]]}
propositions:
  goal: {region: goal, probability: 0.95}
  beacon: {region: beacon, probability: 0.95}
  wall: {region: wall, probability: 0.95}
initial_belief:
  mean: [3, 3, 0, 0]
  covariance: {diag: [0.5, 0.5, 0.01, 0.01]}
formulas:
  reach: G !wall & F goal
  via_beacon: G !wall & F (beacon & F goal)
default_formula: reach
planner:
  time_limit: 10
  guide_time: 0.5
  search_time: 2.0
