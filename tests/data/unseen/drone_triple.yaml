name: warehouse-drone-jerk-stiff
description: >-
  Indoor inspection drone in a 20 x 12 x 6 m warehouse, modelled as a continuous-time triple integrator
  per axis (position, velocity, acceleration; the control is jerk), discretized at 0.1 s. The only sensor
  measures position; velocity and acceleration are never measured. Three overlapping sensing zones: a
  motion-capture cage (best) inside the UWB anchor coverage (medium), and a docking beacon (good) that
  overlaps the UWB coverage's edge; elsewhere visual odometry gives a poor fix. A shelf wall with a gap
  above it and at its far end separates the start from the pick slot.
workspace: {bounds: [[0, 20], [0, 12], [0, 6]]}
system:
  continuous: true
  A: [[0, 0, 0, 1, 0, 0, 0, 0, 0],
      [0, 0, 0, 0, 1, 0, 0, 0, 0],
      [0, 0, 0, 0, 0, 1, 0, 0, 0],
      [0, 0, 0, 0, 0, 0, 1, 0, 0],
      [0, 0, 0, 0, 0, 0, 0, 1, 0],
      [0, 0, 0, 0, 0, 0, 0, 0, 1],
      [0, 0, 0, 0, 0, 0, 0, 0, 0],
      [0, 0, 0, 0, 0, 0, 0, 0, 0],
      [0, 0, 0, 0, 0, 0, 0, 0, 0]]
  B: [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
      [1, 0, 0], [0, 1, 0], [0, 0, 1]]
  C: [[1, 0, 0, 0, 0, 0, 0, 0, 0],
      [0, 1, 0, 0, 0, 0, 0, 0, 0],
      [0, 0, 1, 0, 0, 0, 0, 0, 0]]
  Q: {diag: [0.0, 0.0, 0.0, 0.002, 0.002, 0.002, 0.02, 0.02, 0.02]}
  dt: 0.1
  position: [0, 1, 2]
  state_bounds: [null, null, null, [-1.5, 1.5], [-1.5, 1.5], [-1.0, 1.0], [-2, 2], [-2, 2], [-2, 2]]
  control_bounds: [[-5, 5], [-5, 5], [-5, 5]]
controller:
  lqr: {Q: {diag: [4, 4, 4, 2, 2, 2, 0.2, 0.2, 0.2]}, R: {scaled_identity: [3, 0.02]}}
measurement_noise:
  default: {scaled_identity: [3, 4.0]}
  regions:
    - {region: mocap, R: {scaled_identity: [3, 0.0004]}}
    - {region: dock_beacon, R: {scaled_identity: [3, 0.01]}}
    - {region: uwb, R: {scaled_identity: [3, 0.09]}}
regions:
  mocap: {box: [[1, 7], [1, 7], [0, 4]]}
  uwb: {box: [[0, 14], [0, 12], [0, 6]]}
  dock_beacon: {box: [[12, 20], [0, 12], [0, 6]]}
  shelf: {box: [[9, 11], [0, 9], [0, 4.5]]}
  pick: {box: [[16, 18], [8, 10], [3, 4]]}
  home: {box: [[2, 4], [2, 4], [0.5, 1.5]]}
propositions:
  shelf: {region: shelf, probability: 0.97}
  pick: {region: pick, probability: 0.95}
  home: {region: home, probability: 0.95}
initial_belief:
  mean: [3, 3, 1, 0, 0, 0, 0, 0, 0]
  covariance: {diag: [0.04, 0.04, 0.04, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]}
formulas:
  pick: G !shelf & F pick
  round_trip: G !shelf & F (pick & F home)
default_formula: round_trip
