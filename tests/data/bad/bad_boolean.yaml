name: minimal
workspace:
  bounds:
  - [0, 10]
  - [0, 10]
system:
  A:
  - [1, 0, 0.5, 0]
  - [0, 1, 0, 0.5]
  - [0, 0, 1, 0]
  - [0, 0, 0, 1]
  B:
  - [0.125, 0]
  - [0, 0.125]
  - [0.5, 0]
  - [0, 0.5]
  C: {identity: 4}
  Q:
    scaled_identity: [4, 0.001]
  dt: 0.5
  continuous: maybe
  position: [0, 1]
  control_bounds:
  - [-1, 1]
  - [-1, 1]
controller:
  lqr:
    Q: {identity: 4}
    R: {identity: 2}
measurement_noise:
  default:
    diag: [1, 1, 0.01, 0.01]
  regions:
  - region: a
    R:
      scaled_identity: [4, 0.01]
regions:
  a:
    box:
    - [7, 9]
    - [7, 9]
  o:
    vertices:
    - [4, 4]
    - [6, 4]
    - [6, 6]
    - [4, 6]
propositions:
  a: {region: a, probability: 0.95}
  o: {region: o, probability: 0.9}
initial_belief:
  mean: [1, 1, 0, 0]
  covariance:
    diag: [0.1, 0.1, 0.01, 0.01]
formulas: {reach: G !o & F a}
