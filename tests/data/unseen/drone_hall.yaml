# Problem 3: indoor drone in a 40 m x 30 m x 10 m warehouse. Four rows of racks (6 m tall) leave 4 m
# aisles; a ventilation duct hangs across the hall at 7.5-8.5 m. UWB anchors on the ceiling see the
# drone only above the racks (z >= 7); below, it has an altimeter and optical-flow velocity but no
# horizontal position, so it drifts. It must pick up at g1 (low in the first aisle), then drop at g2 (low
# in the third aisle), then land on the pad at the start, never touching racks, duct or floor clutter.
name: drone_hall
description: indoor drone, racks and a hanging duct, UWB only above the racks, goals low in the aisles
workspace:
  bounds: [[0, 40], [0, 30], [0, 10]]
system:
  A:
    - [1, 0, 0, 0.5, 0, 0]
    - [0, 1, 0, 0, 0.5, 0]
    - [0, 0, 1, 0, 0, 0.5]
    - [0, 0, 0, 1, 0, 0]
    - [0, 0, 0, 0, 1, 0]
    - [0, 0, 0, 0, 0, 1]
  B:
    - [0.125, 0, 0]
    - [0, 0.125, 0]
    - [0, 0, 0.125]
    - [0.5, 0, 0]
    - [0, 0.5, 0]
    - [0, 0, 0.5]
  C: {identity: 6}
  Q: {diag: [0.004, 0.004, 0.002, 0.002, 0.002, 0.001]}
  dt: 0.5
  position: [0, 1, 2]
  state_bounds: [null, null, null, [-1.5, 1.5], [-1.5, 1.5], [-1, 1]]
  control_bounds: [[-1, 1], [-1, 1], [-1, 1]]
controller:
  lqr: {Q: {identity: 6}, R: {identity: 3}}
measurement_noise:
  default: {diag: [1.0e+6, 1.0e+6, 0.02, 0.01, 0.01, 0.01]}
  regions:
    - {region: uwb, R: {diag: [0.02, 0.02, 0.02, 0.01, 0.01, 0.01]}}
regions:
  uwb: {box: [[-5, 45], [-5, 35], [7, 14]]}
  o:
    union:
      - {box: [[5, 35], [4, 6], [0, 6]]}
      - {box: [[5, 35], [10, 12], [0, 6]]}
      - {box: [[5, 35], [16, 18], [0, 6]]}
      - {box: [[5, 35], [22, 24], [0, 6]]}
      - {box: [[18, 20], [0, 30], [7.5, 8.5]]}      # duct
      - {box: [[37, 40], [0, 30], [0, 2]]}          # pallets along the east wall
  g1: {box: [[28, 31], [7, 9], [1, 2.5]]}
  g2: {box: [[8, 11], [19, 21], [1, 2.5]]}
  pad: {box: [[0.5, 3.5], [0.5, 3.5], [0, 1]]}
propositions:
  o: {region: o, probability: 0.95}
  g1: {region: g1, probability: 0.95}
  g2: {region: g2, probability: 0.95}
  pad: {region: pad, probability: 0.95}
initial_belief:
  mean: [2, 2, 0.5, 0, 0, 0]
  covariance: {diag: [0.04, 0.04, 0.01, 0.001, 0.001, 0.001]}
formulas:
  deliver: G !o & F (g1 & F (g2 & F pad))
  pick: G !o & F g1
default_formula: deliver
