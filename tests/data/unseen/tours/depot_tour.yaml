# Depot tour: a delivery robot in an 80 m x 60 m depot hall with four blocks of racks must call at five
# stations (s1..s5) in any order without touching a rack. It measures its velocity well (wheel odometry)
# and its position coarsely (a 3 m fix from ceiling cameras that the racks occlude), except under three
# UWB beacons (west wall, the central cross-aisle, east wall) where the fix is 0.3 m. A station is 4 m x 4 m,
# so holding "in s_i with probability 0.9" needs a spread of about 1.2 m at most: a tour that drifts far from
# the beacons must come back to one to localize. Thresholds: 0.95 for the racks, 0.9 for the stations.
# Units: metres, seconds.
name: depot_tour
description: >-
  2D delivery robot (double integrator, 2 m/s) in an 80 m x 60 m depot with four rack blocks and six 4 m x 4 m
  stations; coarse camera fixes, good UWB fixes under three beacons; visit five stations, never hit a rack.
workspace:
  bounds: [[0, 80], [0, 60]]
system:
  # state [px, py, vx, vy] (m, m/s), control [ax, ay] (m/s^2); double integrator, dt = 0.5 s
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}                       # position fix and wheel-odometry velocity
  # wheel slip: about 4 cm of position and 3 cm/s of velocity per step
  Q: {diag: [0.002, 0.002, 0.001, 0.001]}
  dt: 0.5
  position: [0, 1]
  # speed limit 2 m/s per axis, 1 m/s^2 per axis
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {diag: [1, 1, 2, 2]}, R: {identity: 2}}
measurement_noise:
  # camera fix, 8 m std where the racks occlude the beacons; odometry 0.3 m/s
  default: {diag: [64.0, 64.0, 0.09, 0.09]}
  regions:
    - {region: beacons, R: {diag: [0.09, 0.09, 0.09, 0.09]}}   # under a UWB beacon: 0.3 m
regions:
  # four rack blocks, 16 m x 8 m, with a 12 m cross-aisle (x = 34..46) and a 16 m main aisle (y = 22..38)
  racks:
    union:
      - {box: [[18, 34], [14, 22]]}
      - {box: [[46, 62], [14, 22]]}
      - {box: [[18, 34], [38, 46]]}
      - {box: [[46, 62], [38, 46]]}
  # floor areas the UWB beacons cover: the west wall, the crossing of the aisles, the east wall
  beacons:
    union:
      - {box: [[2, 12], [24, 36]]}
      - {box: [[35, 45], [25, 35]]}
      - {box: [[68, 78], [24, 36]]}
  s1: {box: [[24, 28], [5, 9]]}          # south of the south-west block
  s2: {box: [[67, 71], [15, 19]]}        # east of the south-east block
  s3: {box: [[52, 56], [28, 32]]}        # main aisle, east half
  s4: {box: [[50, 54], [50, 54]]}        # north of the north-east block
  s5: {box: [[8, 12], [40, 44]]}         # west of the north-west block
  s6: {box: [[24, 28], [28, 32]]}        # main aisle, west half
propositions:
  rack: {region: racks, probability: 0.95}
  s1: {region: s1, probability: 0.9}
  s2: {region: s2, probability: 0.9}
  s3: {region: s3, probability: 0.9}
  s4: {region: s4, probability: 0.9}
  s5: {region: s5, probability: 0.9}
  s6: {region: s6, probability: 0.9}
initial_belief:
  # at the charging dock in the south-west corner, at rest, 0.7 m spread
  mean: [4, 4, 0, 0]
  covariance: {diag: [0.5, 0.5, 0.01, 0.01]}
formulas:
  tour: G !rack & F s1 & F s2 & F s3 & F s4 & F s5
  # the west-half route: s6 in the main aisle, then the north-west station, ending at s1
  west: G !rack & F s6 & F s3 & F (s5 & F s1)
default_formula: tour
