# Harbour entry: a small survey boat must pass a 4 m gate in the harbour's breakwater and reach its berth.
# The boat starts with a 1 m position spread (standard deviation) and has no position fix on the water:
# its Doppler log measures velocity, and the only position fixes come from the lighthouse's short-range
# radar on the north mole, off the direct route to the gate. Passing the gate (2 m either side of the
# centre line) with probability 0.95 needs a spread below about 1 m; straight to the gate the spread has
# grown to about 1.1 m and the best bound is about 0.944, so every solution makes a detour into the radar
# strip, which no formula names, and shrinks the spread to about 0.2 m first. The refuelling variant adds
# a stop at the 3 m deep fuel pontoon in the north-east corner, which the spread that grows again after the
# gate (0.55 m there) only just fits. Units: metres, seconds.
name: harbour
description: >-
  2D boat (double integrator) entering a 40 m x 20 m harbour through a 4 m gate in the breakwater; position
  fixes only within reach of the lighthouse radar on the north mole, off the direct route.
workspace:
  bounds: [[0, 40], [0, 20]]
system:
  # state [px, py, vx, vy] (m, m/s), control [ax, ay] (m/s^2); double integrator, dt = 0.5 s
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  # wind and current gusts: about 6 cm of position and 4.5 cm/s of velocity per step
  Q: {diag: [0.004, 0.004, 0.002, 0.002]}
  dt: 0.5
  position: [0, 1]
  # a harbour speed limit of 1.5 m/s (about 3 knots) per axis; 0.5 m/s^2 of thrust per axis
  state_bounds: [null, null, [-1.5, 1.5], [-1.5, 1.5]]
  control_bounds: [[-0.5, 0.5], [-0.5, 0.5]]
controller:
  lqr: {Q: {identity: 4}, R: {scaled_identity: [2, 4.0]}}
measurement_noise:
  # on open water: no position fix (R = 10^6 m^2), the Doppler log gives velocity to 0.1 m/s
  default: {diag: [1.0e+6, 1.0e+6, 0.01, 0.01]}
  regions:
    # within reach of the lighthouse radar: position to about 0.2 m
    - {region: radar, R: {diag: [0.04, 0.04, 0.01, 0.01]}}
regions:
  # the breakwater across the harbour at x = 19..21, with the 4 m gate at y = 8..12
  breakwater:
    union:
      - {box: [[19, 21], [0, 8]]}
      - {box: [[19, 21], [12, 20]]}
  # the lighthouse sits on the north mole; its radar covers this strip of water in front of it
  radar: {box: [[6, 16], [13, 20]]}
  fuel: {box: [[31, 35], [16, 19]]}      # fuel pontoon, north-east corner (3 m deep)
  dock: {box: [[34, 38], [2, 6]]}        # the berth, south-east corner
propositions:
  o: {region: breakwater, probability: 0.95}
  fuel: {region: fuel, probability: 0.95}
  dock: {region: dock, probability: 0.95}
initial_belief:
  # entering from the west on the centre line of the gate, spread 1 m in each direction, at rest
  mean: [3, 10, 0, 0]
  covariance: {diag: [1.0, 1.0, 0.01, 0.01]}
formulas:
  dock: G !o & F dock
  refuel: G !o & F (fuel & F dock)
default_formula: dock
planner:
  time_limit: 60
  guide_time: 0.5
  search_time: 2.0
