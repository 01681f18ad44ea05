# Urban drone delivery (paper, section Evaluations; Fig. 3), reconstructed as docs/scenarios.md explains: GPS
# only above the buildings (region c), but after picking up the package in a the drone must stay out of c; so
# it climbs into c first to localize, then delivers from a to b.
name: drone
description: >-
  3D urban drone delivery: double integrator in 3D, GPS only above 10 m (c), an altimeter everywhere;
  pick up in a at the foot of a building, deliver to b, never fly into c after the pick-up (phi6).
workspace:
  bounds: [[0, 100], [0, 100], [0, 20]]
system:
  # state [px, py, pz, vx, vy, vz], control [ax, ay, az]; double integrator with dt = 0.5 s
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
  Q: {diag: [0.01, 0.01, 0.01, 0.005, 0.005, 0.005]}
  dt: 0.5
  position: [0, 1, 2]
  state_bounds: [null, null, null, [-2, 2], [-2, 2], [-2, 2]]
  control_bounds: [[-1, 1], [-1, 1], [-1, 1]]
controller:
  lqr: {Q: {identity: 6}, R: {identity: 3}}
measurement_noise:
  # no horizontal fix below the roofs; the altimeter measures height everywhere
  default: {diag: [1.0e+6, 1.0e+6, 0.05, 0.01, 0.01, 0.01]}
  regions:
    # GPS horizontally; the altimeter still measures height (a 0.1 GPS height would be worse than the
    # altimeter's 0.05 outside c, which the gated noise rule, rightly, would charge as risk near c)
    - {region: c, R: {diag: [0.1, 0.1, 0.05, 0.01, 0.01, 0.01]}}
regions:
  a: {box: [[0, 20], [0, 20], [0, 3]]}
  b: {box: [[70, 80], [80, 100], [0, 3]]}
  c: {box: [[0, 100], [0, 100], [10, 20]]}
  o:
    union:
      - {box: [[80, 100], [80, 100], [0, 10]]}
      - {box: [[20, 40], [60, 80], [0, 10]]}
      - {box: [[60, 80], [20, 40], [0, 10]]}
propositions:
  a: {region: a, probability: 0.99}
  b: {region: b, probability: 0.99}
  c: {region: c, probability: 0.99}
  o: {region: o, probability: 0.99}
initial_belief:
  mean: [50, 50, 5, 0, 0, 0]
  covariance: {diag: [25, 25, 1, 0.01, 0.01, 0.01]}
formulas:
  phi6: G !o & F (a & F b) & G (a -> G !c)
default_formula: phi6
planner:
  time_limit: 120
  guide_time: 1.5
  search_time: 4.5
  guide_max_steps: 20
  max_steps: 45
