# Warehouse AGV with position-only sensing (C = [I 0]: UWB tags give position, velocity is never
# measured), a 2D double integrator with an LQR from diagonal weights. The UWB is coarse (2 m among the
# steel racks). One overhead camera above the cross aisle gives precise positions (5 cm) in a square
# spot on the floor (2.3 m x 2.3 m, about 5 arriving std on a side, four faces). The task: drive down a
# 1.4 m aisle between two racks and stop in the charging slot (1.2 m x 1.0 m) at its end, at 0.9. The
# slot needs a position std of about 0.28 m; the UWB alone leaves about 0.46 m.
name: agv_camera_spot
description: >-
  2D double integrator with position-only sensing; 1.4 m aisle and a 1.0 m charging slot at 0.9; good
  fixes only in a 2.3 m square camera spot.
workspace:
  bounds: [[0, 30], [0, 16]]
system:
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [0.002, 0.002, 0.00005, 0.00005]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-1.5, 1.5], [-1.5, 1.5]]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {diag: [1, 1, 1, 1]}, R: {identity: 2}}
measurement_noise:
  default: {diag: [4.0, 4.0]}          # UWB through the racks' steel, 2 m
  regions:
    - {region: camera, R: {diag: [0.0025, 0.0025]}}
regions:
  camera: {box: [[10.85, 13.15], [6.85, 9.15]]}
  racks:
    union:
      - {box: [[15.5, 23.5], [4.0, 7.3]]}
      - {box: [[15.5, 23.5], [8.7, 12.0]]}
  slot: {box: [[16.2, 17.4], [7.5, 8.5]]}
propositions:
  racks: {region: racks, probability: 0.9}
  slot: {region: slot, probability: 0.9}
initial_belief:
  mean: [3.0, 8.0, 0.0, 0.0]
  covariance: {diag: [0.25, 0.25, 0.001, 0.001]}
formulas:
  charge: G !racks & F slot
default_formula: charge
