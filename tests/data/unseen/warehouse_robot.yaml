name: warehouse_night_patrol
description: >
  Differential-drive-like holonomic ground robot (2D double integrator, dt 0.5 s) in a warehouse.
  UWB anchors localize it well only in the dock bay where it starts; elsewhere it dead-reckons on
  wheel odometry, whose velocity reading is biased by commanded acceleration (wheel slip), hence D.
  A wall of racking with a 6 m aisle and an open stairwell are hazards.
workspace:
  bounds: [[0, 40], [0, 30]]
system:
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  D: [[0, 0], [0, 0], [0.08, 0], [0, 0.08]]
  Q: {diag: [0.003, 0.003, 0.002, 0.002]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-1.2, 1.2], [-1.2, 1.2]]
  control_bounds: [[-0.8, 0.8], [-0.8, 0.8]]
controller:
  lqr: {Q: {diag: [1, 1, 0.5, 0.5]}, R: {identity: 2}}
measurement_noise:
  default: {diag: [25.0, 25.0, 0.02, 0.02]}
  regions:
    - {region: uwb_bay, R: {diag: [0.04, 0.04, 0.02, 0.02]}}
regions:
  uwb_bay: {box: [[0, 10], [0, 12]]}
  hazard:
    union:
      - {box: [[15, 19], [0, 11]]}             # racking, south part
      - {box: [[15, 19], [17, 30]]}            # racking, north part
      - {vertices: [[26, 12], [31, 12], [33, 15], [28, 17], [25, 15]]}   # open stairwell (pentagon)
  charger: {box: [[30, 35], [22, 27]]}
  inspect: {vertices: [[23, 2], [29, 2], [29, 7], [23, 7]]}
  exit: {box: [[36, 40], [2, 9]]}
propositions:
  hazard: {region: hazard, probability: 0.97}
  charger: {region: charger, probability: 0.95}
  inspect: {region: inspect, probability: 0.9}
  exit: {region: exit, probability: 0.95}
initial_belief:
  mean: [4, 5, 0, 0]
  covariance: {diag: [0.05, 0.05, 0.005, 0.005]}
  estimate_covariance: {diag: [0.3, 0.3, 0.02, 0.02]}
formulas:
  charge_then_exit: G !hazard & F (charger & F exit)
  inspect_recharge: G !hazard & F inspect & F exit & G (inspect -> F charger)
default_formula: charge_then_exit
