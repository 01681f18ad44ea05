# Office maze for a small holonomic robot whose velocity commands are tracked by its wheel controller: a
# single integrator x' = x + B u (n = 2, the position is the whole state, u the commanded velocity). Its
# odometry drifts (Q); a camera fix is available only where it sees one of three AprilTag boards. The floor
# has three strips of rooms: the south and north strips are split into two rooms each, and the middle
# strip has a pillar with a 2 m corridor on either side. The walls between the strips have 1.6 m doors
# (west and east) and one 1 m door in the middle, so the routes between rooms fall into several homotopy
# classes. Staying off the walls with probability 0.97 needs a spread below about 0.37 m in a 1.6 m door
# and about 0.23 m in the 1 m door; the odometry spread grows from about 0.1 m after a fix to 0.37 m
# after about 16 m of driving. So the route matters: from a to b the short way along the north strip arrives at the
# north-east door with too wide a spread, and the way down the east side from the dock to b likewise; both
# formulas need the longer routes through the middle strip past the tag boards, and the 1 m door is a trap
# (no fix is close enough to it). Units: metres, seconds.
name: maze
description: >-
  2D single integrator (commanded velocity) in a 20 m x 20 m office maze: walls with 2 m doors and one
  1.2 m door, a pillar between two corridors, camera fixes only near two tag boards; a four-room tour.
workspace:
  bounds: [[0, 20], [0, 20]]
system:
  # state [px, py] (m), control [vx, vy] (m/s, the commanded velocity), dt = 0.5 s
  A: {identity: 2}
  B: [[0.5, 0], [0, 0.5]]
  C: {identity: 2}
  # odometry drift: about 5.5 cm per step (0.5 m at full speed), i.e. roughly 10 % of the distance driven
  Q: {diag: [0.004, 0.004]}
  dt: 0.5
  position: [0, 1]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  lqr: {Q: {identity: 2}, R: {identity: 2}}
measurement_noise:
  # no absolute position without a tag in view
  default: {diag: [1.0e+6, 1.0e+6]}
  regions:
    - {region: tags, R: {diag: [0.01, 0.01]}}     # a tag board in view: a 10 cm fix
regions:
  walls:
    union:
      # outer walls, 0.5 m thick
      - {box: [[0, 20], [0, 0.5]]}
      - {box: [[0, 20], [19.5, 20]]}
      - {box: [[0, 0.5], [0, 20]]}
      - {box: [[19.5, 20], [0, 20]]}
      # south wall of the middle strip (y = 6.5..7): doors at x = 1.2..2.8, 9.5..10.5 (narrow), 17.2..18.8
      - {box: [[0, 1.2], [6.5, 7]]}
      - {box: [[2.8, 9.5], [6.5, 7]]}
      - {box: [[10.5, 17.2], [6.5, 7]]}
      - {box: [[18.8, 20], [6.5, 7]]}
      # north wall of the middle strip (y = 13..13.5): doors at x = 2.2..3.8 and 16.2..17.8
      - {box: [[0, 2.2], [13, 13.5]]}
      - {box: [[3.8, 16.2], [13, 13.5]]}
      - {box: [[17.8, 20], [13, 13.5]]}
      # partitions between the two south rooms and the two north rooms (open at the middle strip's side)
      - {box: [[9.75, 10.25], [0, 4]]}
      - {box: [[9.75, 10.25], [16, 20]]}
      # the pillar in the middle strip, with 2 m corridors north and south of it
      - {box: [[6, 14], [9, 11]]}
  # where a tag board is in the camera's view: in the south-west room by the dock, at the west end of the
  # middle strip, and in the corridor north of the pillar
  tags:
    union:
      - {box: [[1, 6], [1, 6]]}
      - {box: [[0.5, 5.5], [8, 12.5]]}
      - {box: [[7, 13], [10, 14]]}
  a: {box: [[1.5, 5.5], [15.5, 19]]}      # north-west room
  b: {box: [[14.5, 18.5], [15.5, 19]]}    # north-east room
  c: {box: [[14.5, 18.5], [1, 4.5]]}      # south-east room
  dock: {box: [[1.5, 4.5], [1.5, 4.5]]}   # the robot's dock, south-west room
propositions:
  wall: {region: walls, probability: 0.97}
  a: {region: a, probability: 0.9}
  b: {region: b, probability: 0.9}
  c: {region: c, probability: 0.9}
  dock: {region: dock, probability: 0.9}
initial_belief:
  mean: [3, 3]
  covariance: {diag: [0.01, 0.01]}
formulas:
  b_then_c: G !wall & F (b & F c)
  tour: G !wall & F (a & F (b & F (c & F dock)))
default_formula: tour
planner:
  time_limit: 60
  guide_time: 1.0
  search_time: 4.0
