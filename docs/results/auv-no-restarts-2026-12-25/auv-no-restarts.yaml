# Subsea inspection by an autonomous underwater vehicle (AUV) in 3D, with a 9-dimensional state: position,
# velocity, and the bias of the thrust/accelerometer model (a first-order Gauss-Markov process with a 100 s
# time constant), so that x = [px, py, pz, vx, vy, vz, bx, by, bz] and the true acceleration is u + b.
# z is the height above the flat seabed; the surface is at z = 40. Localization is vertical: a pressure
# sensor gives the depth everywhere (z to 0.1 m); the Doppler velocity log (DVL) has bottom lock only
# within 25 m of the seabed (velocity to 2 cm/s, which also makes the bias observable); GPS works only
# within 3 m of the surface (z >= 37: position to 0.5 m, velocity to 0.1 m/s). The AUV starts in mid-water
# after a long transit with a 4 m horizontal spread, so it cannot enter the 6 m slot of the subsea
# manifold to inspect the wellhead (a) with probability 0.97 of missing the structure (that needs a
# spread below about 1.4 m; straight there the best bound is about 0.92). It must first climb 17 m to the
# surface for a GPS fix, which no formula names, then dive through the 12 m band without bottom lock
# (where the spread grows again from 0.3 m to about 1.7 m before the DVL catches it) and inspect a; the
# mission then inspects the pipeline valve (b), next to a pipeline end termination, and ends at the
# recovery box beside the ship at the surface. Units: metres, seconds; dt = 1 s.
name: auv
description: >-
  3D AUV with position, velocity and accelerometer-bias states (n = 9) in a 200 m x 120 m x 40 m water
  column; depth everywhere, DVL only near the seabed, GPS only at the surface; inspect a wellhead inside a
  manifold's 6 m slot, a valve, and surface at the ship.
workspace:
  bounds: [[0, 200], [0, 120], [0, 40]]
system:
  # p' = p + dt v + dt^2/2 (u + b), v' = v + dt (u + b), b' = 0.99 b (dt = 1 s)
  A:
    - [1, 0, 0, 1, 0, 0, 0.5, 0, 0]
    - [0, 1, 0, 0, 1, 0, 0, 0.5, 0]
    - [0, 0, 1, 0, 0, 1, 0, 0, 0.5]
    - [0, 0, 0, 1, 0, 0, 1, 0, 0]
    - [0, 0, 0, 0, 1, 0, 0, 1, 0]
    - [0, 0, 0, 0, 0, 1, 0, 0, 1]
    - [0, 0, 0, 0, 0, 0, 0.99, 0, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0.99, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0, 0.99]
  B:
    - [0.5, 0, 0]
    - [0, 0.5, 0]
    - [0, 0, 0.5]
    - [1, 0, 0]
    - [0, 1, 0]
    - [0, 0, 1]
    - [0, 0, 0]
    - [0, 0, 0]
    - [0, 0, 0]
  # measured: [px, py, pz, vx, vy, vz]; the bias is never measured directly
  C:
    - [1, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0, 1, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 1, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 1, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 1, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 1, 0, 0, 0]
  # currents and thrust noise: 1 cm of position and 1.4 cm/s of velocity per second; the bias wanders by
  # 0.45 mm/s^2 per second (stationary standard deviation about 3 mm/s^2, a MEMS-grade accelerometer)
  Q: {diag: [0.0001, 0.0001, 0.0001, 0.0002, 0.0002, 0.0002, 2.0e-7, 2.0e-7, 2.0e-7]}
  dt: 1.0
  position: [0, 1, 2]
  # survey speed up to 1.5 m/s horizontally and 0.75 m/s vertically; the bias stays within 5 cm/s^2
  state_bounds: [null, null, null, [-1.5, 1.5], [-1.5, 1.5], [-0.75, 0.75], [-0.05, 0.05], [-0.05, 0.05],
                 [-0.05, 0.05]]
  control_bounds: [[-0.2, 0.2], [-0.2, 0.2], [-0.1, 0.1]]
controller:
  # LQR on position and velocity; the bias is not controllable (it is stable) and carries no weight. The
  # vertical velocity weight is high: with the steering look-ahead of 6 m the AUV cruises at about 1.2 m/s
  # horizontally and dives or climbs at about 0.55 m/s
  lqr:
    Q: {diag: [1, 1, 1, 4, 4, 100, 0, 0, 0]}
    R: {scaled_identity: [3, 20.0]}
measurement_noise:
  # under water without bottom lock: depth only (R_z = 0.01 m^2)
  default: {diag: [1.0e+6, 1.0e+6, 0.01, 1.0e+6, 1.0e+6, 1.0e+6]}
  regions:
    # at the surface (the GPS antenna on the mast is above water within 3 m of it): GPS position (0.5 m)
    # and Doppler velocity (0.1 m/s), depth; no bottom lock from there
    - {region: surface, R: {diag: [0.25, 0.25, 0.01, 0.01, 0.01, 1.0e+6]}}
    # within 25 m of the seabed: the DVL's bottom lock gives the velocity to 2 cm/s
    - {region: bottom_lock, R: {diag: [1.0e+6, 1.0e+6, 0.01, 0.0004, 0.0004, 0.0004]}}
regions:
  surface: {box: [[0, 200], [0, 120], [37, 40]]}
  bottom_lock: {box: [[0, 200], [0, 120], [0, 25]]}
  # the subsea manifold: two 8 m high blocks with a 6 m slot between them (x = 90..96) where the wellhead is
  manifold:
    union:
      - {box: [[80, 90], [40, 70], [0, 8]]}
      - {box: [[96, 106], [40, 70], [0, 8]]}
      - {box: [[140, 150], [20, 30], [0, 6]]}        # a pipeline end termination by the valve
  wellhead: {box: [[91, 95], [52, 58], [2, 6]]}     # inspection box in front of the wellhead, in the slot
  valve: {box: [[150, 156], [20, 26], [1, 5]]}       # inspection box at the pipeline valve
  ship: {box: [[176, 192], [96, 112], [38, 40]]}     # recovery box at the surface beside the ship
propositions:
  o: {region: manifold, probability: 0.97}
  a: {region: wellhead, probability: 0.95}
  b: {region: valve, probability: 0.95}
  ship: {region: ship, probability: 0.95}
initial_belief:
  # 20 m above the seabed, at rest, after a long transit: 4 m horizontal spread, depth known, velocity
  # known to 5 cm/s, bias to 3 mm/s^2
  mean: [30, 60, 20, 0, 0, 0, 0, 0, 0]
  covariance: {diag: [16, 16, 0.01, 0.0025, 0.0025, 0.0025, 1.0e-5, 1.0e-5, 1.0e-5]}
formulas:
  inspect: G !o & F a
  mission: G !o & F (a & F (b & F ship))
default_formula: mission
planner:
  restart_after: 0
  time_limit: 60
  guide_time: 1.5
  search_time: 4.5
  steer_lookahead: 6.0
