# Office delivery robot (holonomic base, modelled as a single integrator x' = x + dt u) that must pass a
# 1.2 m door in a partition wall and reach the mail room. Dead reckoning with coarse wifi fingerprinting
# everywhere, except in a thin strip of floor under a line of ceiling UWB anchors (x in [8.9, 11.1],
# 2.2 m wide) where the position fix is good. Passing the door at 0.97 needs a position std of about
# 0.25 m; dead reckoning arrives at the strip (and at the door) with about 0.45 m, so the robot has to
# stop in the UWB strip first. The strip is about 5 arriving std wide.
name: office_door
description: >-
  2D single integrator: stop in a 2.2 m UWB strip (the only good fixes) before a 1.2 m door at 0.97,
  then reach the mail room at 0.95.
workspace:
  bounds: [[0, 20], [0, 10]]
system:
  A: {identity: 2}
  B: {scaled_identity: [2, 0.5]}   # dt = 0.5 s, u is the commanded velocity
  C: {identity: 2}
  Q: {diag: [0.005, 0.005]}        # wheel slip: 7 cm per step (1 sigma)
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null]
  control_bounds: [[-1, 1], [-1, 1]]
controller:
  K: [[0.6, 0.0], [0.0, 0.6]]      # corrects 30 % of the estimated offset each step (B K = 0.3)
measurement_noise:
  default: {diag: [25.0, 25.0]}    # wifi fingerprinting, 5 m
  regions:
    - {region: uwb, R: {diag: [0.01, 0.01]}}
regions:
  uwb: {box: [[8.9, 11.1], [1.0, 9.0]]}
  wall:
    union:
      - {box: [[11.8, 12.1], [0.0, 4.4]]}
      - {box: [[11.8, 12.1], [5.6, 10.0]]}
  mail: {box: [[15.0, 19.0], [3.0, 7.0]]}
propositions:
  wall: {region: wall, probability: 0.97}
  mail: {region: mail, probability: 0.95}
initial_belief:
  mean: [2.0, 5.0]
  covariance: {diag: [0.1225, 0.1225]}   # 0.35 m after a rough manual placement
formulas:
  deliver: G !wall & F mail
default_formula: deliver
