name: narrow-aisle-amr-tight
description: >-
  Warehouse AMR (double integrator, 25 Hz control, dt = 0.04 s) driving through a 0.8 m wide aisle between
  two 6 m long pallet racks to a charging dock. Lidar scan matching gives a good position and wheel
  odometry a good velocity everywhere, except inside the aisle, where the long parallel racks make the
  scan matching degenerate along the aisle (x): x is poor there, y stays good.
workspace: {bounds: [[0, 12], [0, 6]]}
system:
  A: [[1, 0, 0.04, 0], [0, 1, 0, 0.04], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.0008, 0], [0, 0.0008], [0.04, 0], [0, 0.04]]
  C: {identity: 4}
  Q: {diag: [0.00001, 0.00001, 0.0001, 0.0001]}
  dt: 0.04
  position: [0, 1]
  state_bounds: [null, null, [-1.0, 1.0], [-1.0, 1.0]]
  control_bounds: [[-1.5, 1.5], [-1.5, 1.5]]
controller: {lqr: {Q: {diag: [10, 10, 1, 1]}, R: {scaled_identity: [2, 0.1]}}}
measurement_noise:
  default: {diag: [0.04, 0.04, 0.0025, 0.0025]}
  regions:
    - {region: aisle, R: {diag: [1.0, 0.01, 0.0025, 0.0025]}}
regions:
  rack: {union: [{box: [[2.75, 9.25], [0, 2.85]]}, {box: [[2.75, 9.25], [3.15, 6]]}]}   # racks inflated by the robot's 0.25 m radius
  aisle: {box: [[3, 9], [2.6, 3.4]]}     # where the scan matching degenerates
  dock: {box: [[10.6, 11.4], [2.6, 3.4]]}
  home: {box: [[0.5, 1.5], [2.5, 3.5]]}
propositions:
  rack: {region: rack, probability: 0.99}
  dock: {region: dock, probability: 0.95}
  home: {region: home, probability: 0.95}
initial_belief:
  mean: [1.0, 3.0, 0.0, 0.0]
  covariance: {diag: [0.02, 0.02, 0.0001, 0.0001]}
formulas:
  to_dock: G !rack & F dock
  round_trip: G !rack & F (dock & F home)
default_formula: to_dock
