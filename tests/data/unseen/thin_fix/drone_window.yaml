# Indoor quadrotor (linearized about hover: 6 states, position and velocity, tilt/thrust commands as
# accelerations) that must fly through a 1.2 m x 1.2 m window in a partition wall into a storage bay.
# There is no GPS. Optical flow gives velocity, a barometer altitude (0.3 m), and a weak UWB anchor
# set 4 m. Good 3D fixes come only from the AprilTags on the ceiling (z = 5), which the upward camera
# can read only while the drone flies 1.95 to 2.5 m below them: a layer z in [2.5, 3.05] over the tag
# field (x 5-11, y 2-8). The layer is 0.55 m thick, about 5 std of the arriving altitude belief; the
# window needs about 0.3 m laterally at 0.95 while the UWB alone leaves about 0.45 m.
name: drone_window
description: >-
  3D quadrotor (6 states) through a 1.2 m window at 0.95 into a bay (0.95); good fixes only in a 0.55 m
  thick altitude layer under the ceiling tags.
workspace:
  bounds: [[0, 20], [0, 10], [0, 5]]
system:
  A: [[1, 0, 0, 0.25, 0, 0], [0, 1, 0, 0, 0.25, 0], [0, 0, 1, 0, 0, 0.25],
      [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
  B: [[0.03125, 0, 0], [0, 0.03125, 0], [0, 0, 0.03125],
      [0.25, 0, 0], [0, 0.25, 0], [0, 0, 0.25]]
  C: {identity: 6}
  Q: {diag: [0.001, 0.001, 0.0005, 0.001, 0.001, 0.0005]}
  dt: 0.25
  position: [0, 1, 2]
  state_bounds: [null, null, null, [-1.5, 1.5], [-1.5, 1.5], [-1.0, 1.0]]
  control_bounds: [[-2, 2], [-2, 2], [-2, 2]]
controller:
  lqr: {Q: {diag: [2, 2, 20, 1, 1, 2]}, R: {identity: 3}}   # stiff altitude hold
measurement_noise:
  default: {diag: [16.0, 16.0, 0.09, 0.01, 0.01, 0.01]}   # UWB 4 m, barometer 0.3 m, optical flow 0.1 m/s
  regions:
    - {region: tags, R: {diag: [0.0025, 0.0025, 0.0025, 0.01, 0.01, 0.01]}}
regions:
  tags: {box: [[5.0, 11.0], [2.0, 8.0], [2.5, 3.05]]}
  wall:
    union:
      - {box: [[12.0, 12.4], [0.0, 4.4], [0.0, 5.0]]}
      - {box: [[12.0, 12.4], [5.6, 10.0], [0.0, 5.0]]}
      - {box: [[12.0, 12.4], [4.4, 5.6], [0.0, 2.4]]}
      - {box: [[12.0, 12.4], [4.4, 5.6], [3.6, 5.0]]}
  bay: {box: [[15.0, 19.0], [3.0, 7.0], [1.0, 4.0]]}
propositions:
  wall: {region: wall, probability: 0.95}
  bay: {region: bay, probability: 0.95}
initial_belief:
  mean: [2.0, 5.0, 1.0, 0, 0, 0]
  covariance: {diag: [0.25, 0.25, 0.04, 0.0001, 0.0001, 0.0001]}
formulas:
  through_window: G !wall & F bay
default_formula: through_window
