# A mobile robot in a 10 m x 10 m laboratory visits five instrument stations in a fixed order (a sample
# run: balance, centrifuge, microscope, fridge, then the dock), never touching the benches. The base
# follows its commanded velocity with a first-order lag (time constant about 0.5 s): v' = a v + (1 - a) u,
# p' = p + dt v, with a = 0.67 at dt = 0.2 s, so u is a velocity command, not an acceleration. Motion
# capture covers the centre of the room (1 cm fixes); by the benches the cameras are occluded and only the
# wheel odometry (velocity) is left. An easy problem on purpose: the spread stays small because the
# robot crosses the motion-capture area between most stations, and the stations are wide compared with it;
# what it tests is a five-visit sequence (a 6-state DFA) at a 10 m scale with small, fast steps.
# Units: metres, seconds.
name: lab
description: >-
  2D mobile base with a first-order velocity lag in a 10 m x 10 m lab: benches along the walls and an
  island bench, motion capture in the centre only; visit five stations in order.
workspace:
  bounds: [[0, 10], [0, 10]]
system:
  # state [px, py, vx, vy] (m, m/s), control [ux, uy] (commanded velocity, m/s); dt = 0.2 s
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 0.67, 0], [0, 0, 0, 0.67]]
  B: [[0, 0], [0, 0], [0.33, 0], [0, 0.33]]
  C: {identity: 4}
  # wheel slip: 1 cm of position and 1 cm/s of velocity per step
  Q: {diag: [0.0001, 0.0001, 0.0001, 0.0001]}
  dt: 0.2
  position: [0, 1]
  state_bounds: [null, null, [-0.6, 0.6], [-0.6, 0.6]]
  control_bounds: [[-0.6, 0.6], [-0.6, 0.6]]
controller:
  lqr: {Q: {diag: [10, 10, 1, 1]}, R: {identity: 2}}
measurement_noise:
  # odometry only: velocity to 3 cm/s
  default: {diag: [1.0e+6, 1.0e+6, 0.001, 0.001]}
  regions:
    - {region: mocap, R: {diag: [0.0001, 0.0001, 0.001, 0.001]}}
regions:
  benches:
    union:
      - {box: [[0, 10], [0, 0.8]]}          # south wall bench
      - {box: [[0, 0.8], [0.8, 10]]}        # west wall bench
      - {box: [[9.2, 10], [0.8, 10]]}       # east wall bench
      - {box: [[3, 7], [9.2, 10]]}          # north wall bench, with the doorway on either side
      - {box: [[4, 6], [4.2, 5.8]]}         # island bench in the middle of the room
  mocap: {box: [[2, 8], [2, 8]]}
  balance: {box: [[1, 2], [1, 2]]}          # south-west corner
  centrifuge: {box: [[8, 9], [1, 2]]}       # south-east corner
  microscope: {box: [[8, 9], [6, 7]]}       # east bench
  fridge: {box: [[4, 6], [8.2, 9]]}         # in front of the north bench
  dock: {box: [[1, 2.2], [6, 7.2]]}         # charging dock, west bench
propositions:
  bench: {region: benches, probability: 0.95}
  s1: {region: balance, probability: 0.9}
  s2: {region: centrifuge, probability: 0.9}
  s3: {region: microscope, probability: 0.9}
  s4: {region: fridge, probability: 0.9}
  s5: {region: dock, probability: 0.9}
initial_belief:
  mean: [5, 3, 0, 0]
  covariance: {diag: [0.0025, 0.0025, 0.0001, 0.0001]}
formulas:
  run: G !bench & F (s1 & F (s2 & F (s3 & F (s4 & F s5))))
  both: G !bench & F s3 & F s1             # either order
default_formula: run
planner:
  time_limit: 60
  guide_time: 0.5
  search_time: 2.0
  guide_radius: 2.0
  steer_lookahead: 1.0
  max_steps: 30
