name: sea_survey
description: >
  Slow survey ship (3 m/s top speed, 0.02 m/s^2) on a 5 km x 3 km sea area, 10 s steps, double
  integrator. GPS (5 m) and a speed log everywhere except a jammed zone in the middle, where only the
  speed log works. Survey boxes inside and outside the jammed zone, then the port; avoid the shoals.
workspace: {bounds: [[0, 5000], [0, 3000]]}
system:
  A: [[1, 0, 10, 0], [0, 1, 0, 10], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[50, 0], [0, 50], [10, 0], [0, 10]]
  C: {identity: 4}
  Q: {diag: [4.0, 4.0, 1.0e-4, 1.0e-4]}
  dt: 10
  position: [0, 1]
  state_bounds: [null, null, [-3, 3], [-3, 3]]
  control_bounds: [[-0.02, 0.02], [-0.02, 0.02]]
controller: {lqr: {Q: {diag: [1.0e-4, 1.0e-4, 0.1, 0.1]}, R: {diag: [100.0, 100.0]}}}
measurement_noise:
  default: {diag: [25.0, 25.0, 0.0025, 0.0025]}
  regions:
    - region: jammed
      R: {diag: [1.0e+8, 1.0e+8, 0.0025, 0.0025]}
regions:
  jammed: {box: [[1700, 3300], [700, 2300]]}
  survey: {box: [[2400, 2600], [1400, 1600]]}
  survey2: {box: [[3800, 4100], [300, 600]]}
  port: {box: [[4700, 4950], [2700, 2950]]}
  shoal:
    union:
      - box: [[2100, 2250], [1100, 1900]]
      - vertices: [[4300, 2400], [4600, 2500], [4400, 2800]]
      - halfspaces: {A: [[-1, 0], [0, -1], [1, 1]], b: [-1000, -2400, 3900]}
propositions:
  shoal: {region: shoal, probability: 0.95}
  survey: {region: survey, probability: 0.9}
  survey2: {region: survey2, probability: 0.9}
  port: {region: port, probability: 0.95}
initial_belief:
  mean: [300, 300, 0, 0]
  covariance: {diag: [100.0, 100.0, 0.01, 0.01]}
formulas:
  unordered: G !shoal & F survey & F port
  two_surveys: G !shoal & F survey & F survey2 & F port
default_formula: unordered
