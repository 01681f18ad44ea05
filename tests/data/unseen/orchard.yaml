name: orchard
description: A 2D ground robot in a 80 m x 50 m orchard; RTK fixes only in the open lane at the north edge and near a base station; rows of trees are obstacles.
workspace:
  bounds: [[0, 80], [0, 50]]
system:
  dt: 0.5
  continuous: true
  A: [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -0.2, 0], [0, 0, 0, -0.2]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: {identity: 4}
  Q: {diag: [0.002, 0.002, 0.004, 0.004]}
  position: [0, 1]
  state_bounds: [null, null, [-2.0, 2.0], [-2.0, 2.0]]
  control_bounds: [[-1.5, 1.5], [-1.5, 1.5]]
controller:
  lqr: {Q: {diag: [1, 1, 0.5, 0.5]}, R: {diag: [2, 2]}}
measurement_noise:
  default: {diag: [25.0, 25.0, 0.05, 0.05]}
  regions:
    - {region: lane, R: {diag: [0.05, 0.05, 0.01, 0.01]}}
    - {region: base, R: {diag: [0.2, 0.2, 0.01, 0.01]}}
regions:
  lane: {box: [[0, 80], [43, 50]]}
  base: {box: [[2, 10], [2, 10]]}
  trees:
    union:
      - {box: [[15, 65], [12, 14]]}
      - {box: [[15, 65], [22, 24]]}
      - {box: [[15, 65], [32, 34]]}
  shed: {box: [[70, 78], [2, 8]]}
  sample: {box: [[40, 46], [26, 30]]}
propositions:
  t: {region: trees, probability: 0.97}
  shed: {region: shed, probability: 0.95}
  sample: {region: sample, probability: 0.9}
initial_belief:
  mean: [5, 5, 0, 0]
  covariance: {diag: [1.0, 1.0, 0.01, 0.01]}
formulas:
  deliver: "G !t & F shed"
  inspect: "G !t & F (sample & F shed)"
default_formula: inspect
