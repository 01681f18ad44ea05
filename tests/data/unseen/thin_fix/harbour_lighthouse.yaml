# Survey ASV in a fjord harbour where GNSS is useless (cliff multipath: 10 m). The only good position
# fixes come from the lighthouse radar on the breakwater's north end, which tracks the boat only in a
# 4 m strip of water along the north quay wall (y in [26, 30], the workspace's north edge). The task is
# a return trip: leave the marina, pass the 1.6 m gap in the breakwater, touch the mooring buoy
# outside, and come back through the same gap to the marina. Dead reckoning on the Doppler log arrives
# at the strip with about 0.7 m of position std, too much for the gap (about 0.4 m at 0.95), so the
# boat must visit the radar strip before each passage. The strip is about 5.5 arriving std wide and is
# drawn up to the workspace edge, the way the chart shows it.
# Dynamics: double integrator per axis, dt = 1 s, with a hand-tuned PD gain (kp 0.2, kd 0.8: closed-loop
# poles 0.5 and 0.6 per axis, no overshoot).
name: harbour_lighthouse
description: >-
  2D double integrator with a hand-picked gain, return trip marina -> buoy -> marina through a 1.6 m
  breakwater gap at 0.95; good fixes only in a 4 m radar strip along the north edge.
workspace:
  bounds: [[0, 60], [0, 30]]
system:
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.5, 0], [0, 0.5], [1, 0], [0, 1]]
  C: {identity: 4}                  # position fix + Doppler log velocity
  Q: {diag: [0.005, 0.005, 0.0002, 0.0002]}   # current and wind gusts
  dt: 1.0
  position: [0, 1]
  state_bounds: [null, null, [-1.5, 1.5], [-1.5, 1.5]]
  control_bounds: [[-0.5, 0.5], [-0.5, 0.5]]
controller:
  K: [[0.2, 0.0, 0.8, 0.0], [0.0, 0.2, 0.0, 0.8]]
measurement_noise:
  default: {diag: [100.0, 100.0, 0.0025, 0.0025]}   # multipath GNSS 10 m, Doppler log 0.05 m/s
  regions:
    - {region: radar, R: {diag: [0.04, 0.04, 0.0025, 0.0025]}}   # radar 0.2 m
regions:
  radar: {box: [[22.0, 40.0], [26.0, 30.0]]}
  breakwater:
    union:
      - {box: [[30.0, 32.0], [0.0, 22.8]]}
      - {box: [[30.0, 32.0], [24.4, 30.0]]}
  buoy: {box: [[45.0, 49.0], [12.0, 16.0]]}
  marina: {box: [[2.0, 10.0], [2.0, 10.0]]}
propositions:
  breakwater: {region: breakwater, probability: 0.95}
  buoy: {region: buoy, probability: 0.9}
  marina: {region: marina, probability: 0.9}
initial_belief:
  mean: [6.0, 6.0, 0.0, 0.0]
  covariance: {diag: [0.36, 0.36, 0.0001, 0.0001]}   # 0.6 m: the marina's pontoon GPS is poor too
formulas:
  round_trip: G !breakwater & F (buoy & F marina)
  out: G !breakwater & F buoy
default_formula: round_trip
