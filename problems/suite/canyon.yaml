# Bridge inspection by a drone in a 1 km canyon, with a 12-dimensional state: position p, air-relative
# velocity v, wind w (gusts as a first-order Gauss-Markov process, time constant 5 s, about 0.25 m/s) and
# accelerometer bias b (time constant 250 s), x = [p, v, w, b], each in 3D. The ground velocity is v + w,
# and the true acceleration is u + b:
#   p' = p + dt (v + w) + dt^2/2 (u + b),  v' = v + dt (u + b),  w' = 0.905 w,  b' = 0.998 b  (dt = 0.5 s).
# Sensors, in vertical layers: a barometer (height to 1 m) and an air-data probe (air-relative velocity to
# 0.3 m/s) work everywhere; GPS gives 1.5 m above the rim (z >= 105 m, open sky) and a poor 6 m in the
# canyon's upper part (z = 60..105, a strip of sky); below 60 m there is none, and the unobserved wind
# makes the position drift. The drone starts 30 m above the canyon floor at the canyon mouth with a 10 m
# horizontal spread. The inspection box in front of the bridge pier's west face, below the deck, is 20 m
# across and needs a spread below about 3.9 m (probability 0.97); flying up the canyon at low level the
# spread only grows (11.7 m at the pier), so the drone must first climb out of the low canyon for a fix,
# which no formula names, and the 70 m descent to the pier afterwards costs most of the margin (about
# 3.8 m on arrival). The survey then lands at the camp at the canyon's far end, crossing the bridge deck
# (above it, or below it beside the pier). Thresholds: 0.99 for the terrain and the bridge, 0.97 for the
# inspection, 0.95 for the landing. Units: metres, seconds.
name: canyon
description: >-
  3D drone with wind and accelerometer-bias states (n = 12) in a 1000 m x 400 m x 150 m canyon: GPS only
  above the rim; inspect a bridge pier under the deck, then land at the camp.
workspace:
  bounds: [[0, 1000], [0, 400], [0, 150]]
system:
  A:
    - [1, 0, 0, 0.5, 0, 0, 0.5, 0, 0, 0.125, 0, 0]
    - [0, 1, 0, 0, 0.5, 0, 0, 0.5, 0, 0, 0.125, 0]
    - [0, 0, 1, 0, 0, 0.5, 0, 0, 0.5, 0, 0, 0.125]
    - [0, 0, 0, 1, 0, 0, 0, 0, 0, 0.5, 0, 0]
    - [0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0.5, 0]
    - [0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0.5]
    - [0, 0, 0, 0, 0, 0, 0.905, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0.905, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0, 0.905, 0, 0, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0, 0, 0.998, 0, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.998, 0]
    - [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.998]
  B:
    - [0.125, 0, 0]
    - [0, 0.125, 0]
    - [0, 0, 0.125]
    - [0.5, 0, 0]
    - [0, 0.5, 0]
    - [0, 0, 0.5]
    - [0, 0, 0]
    - [0, 0, 0]
    - [0, 0, 0]
    - [0, 0, 0]
    - [0, 0, 0]
    - [0, 0, 0]
  # measured: GPS [px, py, pz], barometer pz, air data [vx, vy, vz]
  C:
    - [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0]
  # per step: 5 cm of position and 5 cm/s of velocity; the wind's driving noise gives it a stationary
  # 0.25 m/s (0.0625 (1 - 0.905^2)), the bias's gives it 0.05 m/s^2 (0.0025 (1 - 0.998^2))
  Q: {diag: [0.0025, 0.0025, 0.0025, 0.0025, 0.0025, 0.0025, 0.0113, 0.0113, 0.0113, 1.0e-5, 1.0e-5, 1.0e-5]}
  dt: 0.5
  position: [0, 1, 2]
  # airspeed up to 10 m/s horizontally and 4 m/s vertically; the wind and bias stay within 3 m/s, 0.3 m/s^2
  state_bounds: [null, null, null, [-10, 10], [-10, 10], [-4, 4], [-3, 3], [-3, 3], [-3, 3], [-0.3, 0.3],
                 [-0.3, 0.3], [-0.3, 0.3]]
  control_bounds: [[-2, 2], [-2, 2], [-1.5, 1.5]]
controller:
  # with the 30 m steering look-ahead: about 8.6 m/s horizontally, 3.6 m/s climbing or descending
  lqr:
    Q: {diag: [1, 1, 1, 4, 4, 50, 0, 0, 0, 0, 0, 0]}
    R: {scaled_identity: [3, 10.0]}
measurement_noise:
  # in the canyon: no GPS
  default: {diag: [1.0e+6, 1.0e+6, 1.0e+6, 1.0, 0.09, 0.09, 0.09]}
  regions:
    - {region: open_sky, R: {diag: [2.25, 2.25, 9.0, 1.0, 0.09, 0.09, 0.09]}}
    # in the canyon's upper part the receiver still sees a strip of sky: a poor 6 m fix
    - {region: sky_strip, R: {diag: [36.0, 36.0, 100.0, 1.0, 0.09, 0.09, 0.09]}}
regions:
  open_sky: {box: [[0, 1000], [0, 400], [105, 150]]}
  sky_strip: {box: [[0, 1000], [120, 280], [60, 105]]}
  terrain:
    union:
      - {box: [[0, 1000], [0, 120], [0, 100]]}       # south cliff and plateau, rim at 100 m
      - {box: [[0, 1000], [280, 400], [0, 100]]}     # north cliff and plateau
      - {box: [[490, 510], [120, 280], [60, 70]]}    # the bridge deck across the canyon
      - {box: [[495, 505], [190, 210], [0, 60]]}     # its pier
  inspect: {box: [[470, 490], [190, 210], [20, 40]]}  # in front of the pier's west face, below the deck
  camp: {box: [[920, 980], [170, 230], [0, 8]]}       # landing zone on the canyon floor
propositions:
  o: {region: terrain, probability: 0.99}
  inspect: {region: inspect, probability: 0.97}
  camp: {region: camp, probability: 0.95}
initial_belief:
  # at the canyon mouth, 30 m up, hovering; GPS lost a while ago: 10 m horizontal spread
  mean: [40, 200, 30, 0, 0, 0, 0, 0, 0, 0, 0, 0]
  covariance: {diag: [100, 100, 1, 0.01, 0.01, 0.01, 0.0625, 0.0625, 0.0625, 0.0025, 0.0025, 0.0025]}
formulas:
  inspect: G !o & F inspect
  survey: G !o & F (inspect & F camp)
default_formula: survey
planner:
  time_limit: 60
  guide_time: 1.5
  search_time: 4.5
  guide_radius: 60.0
  steer_lookahead: 30.0
