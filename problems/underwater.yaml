# Underwater cave inspection (paper, section Evaluations; Fig. 2), reconstructed as docs/scenarios.md explains:
# the robot gets a position fix only at the surface (region c), so it must localize there before it can pass
# the gap in the cave ceiling and reach a with probability 0.95.
name: underwater
description: >-
  2D underwater cave inspection: double integrator, position fix only at the surface (c), obstacles o
  (the cave ceiling with a gap at x in [80, 95] and a rock); tasks phi1..phi5 of the paper's Table I.
workspace:
  # y below -60 (down to -80) is the surface layer of the authors' half-plane c (y < -40); see docs/scenarios.md
  bounds: [[0, 100], [-80, 100]]
system:
  # state [px, py, vx, vy], control [ax, ay]; double integrator with dt = 0.5 s
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  Q: {diag: [0.01, 0.01, 0.005, 0.005]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {identity: 4}, R: {identity: 2}}
measurement_noise:
  # no position fix under water (velocity from the IMU/DVL); GPS-grade position at the surface
  default: {diag: [1.0e+6, 1.0e+6, 0.01, 0.01]}
  regions:
    - {region: c, R: {diag: [0.1, 0.1, 0.01, 0.01]}}
regions:
  a: {box: [[0, 20], [80, 100]]}
  b: {box: [[80, 100], [80, 100]]}
  c: {box: [[0, 100], [-80, -40]]}
  o:
    union:
      - {box: [[0, 80], [50, 70]]}     # cave ceiling, left of the gap
      - {box: [[95, 100], [50, 70]]}   # cave ceiling, right of the gap
      - {box: [[10, 50], [-50, -40]]}  # rock near the surface
propositions:
  a: {region: a, probability: 0.95}
  b: {region: b, probability: 0.95}
  c: {region: c, probability: 0.95}
  o: {region: o, probability: 0.95}
initial_belief:
  mean: [10, 0, 0, 0]
  covariance: {diag: [25, 25, 0.01, 0.01]}
formulas:
  phi1: G !o & F a
  phi2: G !o & F (a & F c)
  phi3: G !o & F (a & F c) & F (b & F c)
  phi4: G !o & F (a & F (c & F (a & F c)))
  phi5: >-
    G !o & F (a & F (c & (G !o & F (a & F c) & F (b & F c))))
    & F (b & F (c & (G !o & F (a & F c) & F (b & F c))))
default_formula: phi1
planner:
  time_limit: 120
  guide_time: 1.0
  search_time: 4.0
  guide_max_steps: 20
  max_steps: 45
