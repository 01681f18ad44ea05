name: mocap_lab_calibration_mark
description: >
  Same lab robot; the task asks it to stop on a 2 cm x 2 cm calibration mark with probability 0.99,
  tighter than the 1 cm mocap accuracy and the process noise allow.
workspace:
  bounds: [[0, 8], [0, 6]]
system:
  continuous: true
  A: [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -0.5, 0], [0, 0, 0, -0.5]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [0.0, 0.0, 0.02, 0.02]}
  dt: 0.1
  position: [0, 1]
  state_bounds: [null, null, [-0.8, 0.8], [-0.8, 0.8]]
  control_bounds: [[-1.0, 1.0], [-1.0, 1.0]]
controller:
  lqr: {Q: {diag: [10, 10, 1, 1]}, R: {identity: 2}}
measurement_noise:
  default: {diag: [1.0e-4, 1.0e-4]}
regions:
  obstacles:
    union:
      - {box: [[3, 5], [2.5, 3.5]]}
  mark: {box: [[6.99, 7.01], [4.99, 5.01]]}
propositions:
  o: {region: obstacles, probability: 0.99}
  mark: {region: mark, probability: 0.99}
initial_belief:
  mean: [4, 1, 0, 0]
  covariance: {diag: [0.01, 0.01, 0.001, 0.001]}
formulas:
  calibrate: G !o & F mark
default_formula: calibrate
