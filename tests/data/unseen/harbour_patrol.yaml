name: harbour-patrol
description: >-
  Autonomous patrol boat in a 200 x 120 m harbour basin. Velocity-commanded hull (single integrator in
  position) pushed by a slowly varying tidal current (first-order Gauss-Markov state, never measured
  directly). GPS everywhere (2 m), a shore radar gives 0.5 m fixes near the control tower, and under
  the road bridge GPS is lost (20 m). Three piers stick out into the basin; three checkpoints must be
  patrolled.
workspace: {bounds: [[0, 200], [0, 120]]}
system:
  # state: px, py, cx, cy (current, m/s); control: commanded water-relative velocity
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 0.98, 0], [0, 0, 0, 0.98]]
  B: [[1, 0], [0, 1], [0, 0], [0, 0]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [0.05, 0.05, 0.0004, 0.0004]}
  dt: 1.0
  position: [0, 1]
  state_bounds: [null, null, [-0.5, 0.5], [-0.5, 0.5]]
  control_bounds: [[-3, 3], [-3, 3]]
controller: {lqr: {Q: {diag: [1, 1, 0, 0]}, R: {scaled_identity: [2, 2.0]}}}
measurement_noise:
  default: {scaled_identity: [2, 4.0]}
  regions:
    - {region: bridge, R: {scaled_identity: [2, 400.0]}}
    - {region: radar, R: {scaled_identity: [2, 0.25]}}
regions:
  piers: {union: [{box: [[40, 50], [0, 60]]}, {box: [[100, 110], [50, 120]]}, {box: [[150, 160], [0, 45]]}]}
  bridge: {box: [[120, 140], [0, 120]]}
  radar: {box: [[0, 40], [70, 120]]}
  a: {box: [[15, 30], [20, 35]]}
  b: {box: [[75, 90], [90, 105]]}
  c: {box: [[175, 190], [15, 30]]}
  tower: {box: [[5, 15], [100, 110]]}
propositions:
  piers: {region: piers, probability: 0.97}
  a: {region: a, probability: 0.95}
  b: {region: b, probability: 0.95}
  c: {region: c, probability: 0.95}
  tower: {region: tower, probability: 0.95}
initial_belief:
  mean: [10, 105, 0, 0]
  covariance: {diag: [1.0, 1.0, 0.04, 0.04]}
formulas:
  any_order: G !piers & F a & F b & F c
  a_b_a: G !piers & F (a & F (b & F a))
  check_in_first: G !piers & (!b U a) & F b & F tower
default_formula: any_order
