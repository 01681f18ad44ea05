# Warehouse order picking with position-only sensing. An automated guided vehicle (AGV) localizes with an
# ultra-wideband (UWB) system: C = [I 0], the only measurement is the position (p = d = 2); velocity is
# never measured and the filter estimates it from successive positions. Where one of the four ceiling
# anchors sees the AGV directly the fix is good (0.3 m); elsewhere the racks block the ranges and the fix
# degrades to about 4 m, and the spread settles at about 1.1 m, too coarse for the 3 m picking aisles
# (keeping off the racks with probability 0.95 needs a spread below about 0.75 m in an aisle's centre).
# After a fix the spread grows back from 0.3 m to 0.75 m within about 8 m of travel, so the AGV must
# localize under an anchor right before each pick and again after it; the picks sit near the aisle ends by
# the cross-aisle anchors. Task: pick a, then pick b, then drop the load at the shipping dock, never
# touching a rack. Thresholds: 0.95 for the racks, 0.9 for the picks and the dock. Units: metres, seconds.
name: warehouse
description: >-
  2D AGV (double integrator) in a 60 m x 40 m warehouse with six rows of racks and 3-4 m aisles; position-only
  UWB sensing, good under four ceiling anchors and coarse elsewhere; pick a, pick b, then drop.
workspace:
  bounds: [[0, 60], [0, 40]]
system:
  # state [px, py, vx, vy] (m, m/s), control [ax, ay] (m/s^2); double integrator, dt = 0.5 s
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]        # UWB: position only
  # wheel slip on a smooth floor: about 3 cm of position and 1.7 cm/s of velocity per step
  Q: {diag: [0.001, 0.001, 0.0003, 0.0003]}
  dt: 0.5
  position: [0, 1]
  # the AGV's speed limit inside the warehouse: 1.5 m/s per axis; 1 m/s^2 per axis
  state_bounds: [null, null, [-1.5, 1.5], [-1.5, 1.5]]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {diag: [1, 1, 2, 2]}, R: {identity: 2}}
measurement_noise:
  # between the racks the UWB ranges are blocked: a 4 m fix (R = 16 m^2)
  default: {diag: [16.0, 16.0]}
  regions:
    - {region: anchors, R: {diag: [0.09, 0.09]}}    # under a ceiling anchor: a 0.3 m fix
regions:
  # two blocks of racks (x = 14..26 and 34..46), six rows each, 2 m deep; 3 m picking aisles between rows
  # 1-2, 2-3, 4-5 and 5-6, a 4 m main aisle at y = 18..22, and an 8 m cross-aisle between the blocks
  racks:
    union:
      - {box: [[14, 26], [6, 8]]}
      - {box: [[34, 46], [6, 8]]}
      - {box: [[14, 26], [11, 13]]}
      - {box: [[34, 46], [11, 13]]}
      - {box: [[14, 26], [16, 18]]}
      - {box: [[34, 46], [16, 18]]}
      - {box: [[14, 26], [22, 24]]}
      - {box: [[34, 46], [22, 24]]}
      - {box: [[14, 26], [27, 29]]}
      - {box: [[34, 46], [27, 29]]}
      - {box: [[14, 26], [32, 34]]}
      - {box: [[34, 46], [32, 34]]}
  # the floor areas where the four ceiling anchors see the AGV directly: two over the cross-aisle, one at
  # each end of the main aisle
  anchors:
    union:
      - {box: [[26, 34], [6, 14]]}
      - {box: [[26, 34], [26, 34]]}
      - {box: [[4, 12], [16, 24]]}
      - {box: [[48, 56], [16, 24]]}
  a: {box: [[20, 25], [8, 11]]}          # pick face in a 3 m aisle of the west block, 1 m from its east end
  b: {box: [[35, 40], [29, 32]]}         # pick face in a 3 m aisle of the east block, 1 m from its west end
  drop: {box: [[53, 59], [0, 5]]}        # shipping dock, south-east corner
propositions:
  shelf: {region: racks, probability: 0.95}
  a: {region: a, probability: 0.9}
  b: {region: b, probability: 0.9}
  drop: {region: drop, probability: 0.9}
initial_belief:
  # at the charging station on the west wall, at rest; 0.5 m spread
  mean: [1.5, 30, 0, 0]
  covariance: {diag: [0.25, 0.25, 0.01, 0.01]}
formulas:
  pick: G !shelf & F (a & F (b & F drop))
  pick_a: G !shelf & F (a & F drop)
default_formula: pick
planner:
  time_limit: 60
  guide_time: 1.0
  search_time: 4.0
