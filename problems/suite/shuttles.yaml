# Two shuttles on one 30 m rail in a storage system, planned together: the state vector holds both, and
# the "workspace" is their joint configuration space (x1, x2), the positions of shuttle 1 and shuttle 2
# along the rail. Regions in this plane are joint conditions: the crash region is every configuration in
# which the shuttles' centres are closer than 1.5 m (or in the wrong order, since they cannot pass each
# other: x2 - x1 <= 1.5), the handover is the two shuttles side by side, 2-3.5 m apart, at the transfer
# station, and a strip such as x1 in [17, 21] is a condition on shuttle 1 alone.
# Each shuttle's encoder measures its speed; its position comes only from its own RFID tag beside the rail,
# and the tags are placed awkwardly: shuttle 1's beyond the transfer station (read within x1 = 17..21,
# reachable only while shuttle 2 waits further right), shuttle 2's before it (x2 = 8..12, reachable only
# once shuttle 1 has backed off to the left). The handover (gap x2 - x1 within the arm's 2-3.5 m, with
# probability 0.95) needs the gap's spread below about 0.35 m; with the 0.5 m start spreads it is 0.7 m,
# and with one shuttle localized still 0.5 m, so both must fetch a fix first, in a coordinated order the
# formula does not name: shuttle 1 forward to its tag while shuttle 2 waits, back, shuttle 2 to its tag,
# then both to the transfer station (or the other way round). Then shuttle 2 delivers at the east end
# while shuttle 1 is home in the west. Thresholds: 0.99 for the crash, 0.95 for the rest. Units: metres,
# seconds.
name: shuttles
description: >-
  Two double-integrator shuttles on one rail, planned jointly in their configuration space (x1, x2): no
  crash (x2 - x1 > 1.5 with 0.99), position fixes only at each shuttle's own tag, on the far side of the
  transfer station; hand over side by side, then deliver east while shuttle 1 is home west.
workspace:
  bounds: [[0, 30], [0, 30]]
system:
  # state [x1, x2, v1, v2] (m, m/s), control [a1, a2] (m/s^2); two double integrators, dt = 0.5 s
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  # wheel slip on the rail: about 1.4 cm of position and of speed (cm/s) per step and shuttle
  Q: {diag: [0.0002, 0.0002, 0.0002, 0.0002]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-1, 1], [-1, 1]]
  control_bounds: [[-0.5, 0.5], [-0.5, 0.5]]
controller:
  lqr: {Q: {identity: 4}, R: {scaled_identity: [2, 2.0]}}
measurement_noise:
  # encoders: speed to 2 cm/s; no position
  default: {diag: [1.0e+6, 1.0e+6, 0.0004, 0.0004]}
  regions:
    # both shuttles at their tags at once (x1 in [17, 21] and x2 in [8, 12], which lies inside the crash
    # region, listed for completeness), then each alone: a 5 cm fix of that shuttle
    - {region: both_tags, R: {diag: [0.0025, 0.0025, 0.0004, 0.0004]}}
    - {region: tag1, R: {diag: [0.0025, 1.0e+6, 0.0004, 0.0004]}}
    - {region: tag2, R: {diag: [1.0e+6, 0.0025, 0.0004, 0.0004]}}
regions:
  # x2 - x1 <= 1.5 inside the rail's square: centres closer than 1.5 m, or in the wrong order
  crash: {vertices: [[0, 0], [30, 0], [30, 30], [28.5, 30], [0, 1.5]]}
  # within 2 m of a shuttle's tag (its reader sees the tag), wherever the other shuttle is
  tag1: {box: [[17, 21], [0, 30]]}
  tag2: {box: [[0, 30], [8, 12]]}
  both_tags: {box: [[17, 21], [8, 12]]}
  # side by side at the transfer station: x1 in [13, 15] and 2 <= x2 - x1 <= 3.5 (the transfer arm's reach)
  handover: {vertices: [[13, 15], [15, 17], [15, 18.5], [13, 16.5]]}
  deliver: {box: [[0, 30], [27, 29]]}              # shuttle 2 at the east end's output station
  home: {box: [[1, 3], [0, 30]]}                   # shuttle 1 at its west parking spot
propositions:
  crash: {region: crash, probability: 0.99}
  handover: {region: handover, probability: 0.95}
  deliver: {region: deliver, probability: 0.95}
  home: {region: home, probability: 0.95}
initial_belief:
  # shuttle 1 parked at the west end, shuttle 2 at the east end, both at rest; 0.5 m spread each
  mean: [2, 25, 0, 0]
  covariance: {diag: [0.25, 0.25, 0.0004, 0.0004]}
formulas:
  handover: G !crash & F handover
  shift: G !crash & F (handover & F (deliver & home))
default_formula: shift
planner:
  time_limit: 60
  guide_time: 1.0
  search_time: 4.0
  # a 2 m look-ahead makes the steering law cruise at about 0.9 m/s, inside the 1 m/s speed limit
  steer_lookahead: 2.0
