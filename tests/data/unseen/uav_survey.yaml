# Fixed-wing survey UAV over a 40 km x 30 km area, modelled as a planar double integrator at dt = 5 s
# (ground speed at most 30 m/s per axis, 2 m/s^2). GPS position (30 m) and velocity everywhere except in a
# GPS-jamming zone (hexagon, 6 km radius) where only airspeed/heading dead reckoning is left (position
# useless, velocity 2 m/s). Restricted airspace to the south leaves a 1.3 km corridor between it and the
# jamming zone; the survey site lies just beyond the jammer. Survey, photograph a second site, return.
# Units: m, s.
name: survey_uav
description: 40 km fixed-wing survey past a GPS jamming zone (worse measurements) with restricted airspace.
workspace:
  bounds: [[0, 40000], [0, 30000]]
system:
  A: [[1, 0, 5, 0], [0, 1, 0, 5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[12.5, 0], [0, 12.5], [5, 0], [0, 5]]
  C: {identity: 4}
  Q: {diag: [25.0, 25.0, 0.25, 0.25]}
  dt: 5.0
  position: [0, 1]
  state_bounds: [null, null, [-30, 30], [-30, 30]]
  control_bounds: [[-2, 2], [-2, 2]]
controller:
  lqr: {Q: {diag: [0.01, 0.01, 1, 1]}, R: {diag: [10, 10]}}
measurement_noise:
  default: {diag: [900.0, 900.0, 0.25, 0.25]}
  regions:
    - {region: jammer, R: {diag: [4.0e+8, 4.0e+8, 4.0, 4.0]}}
regions:
  jammer:
    vertices: [[26000, 16000], [23000, 21196], [17000, 21196], [14000, 16000], [17000, 10804], [23000, 10804]]
  restricted: {box: [[12000, 30000], [0, 9500]]}
  survey: {box: [[26500, 29000], [13000, 17000]]}
  photo:
    vertices: [[33000, 24000], [36000, 24500], [35500, 27500], [32500, 27000]]
  base: {box: [[1000, 5000], [1000, 5000]]}
propositions:
  nofly: {region: restricted, probability: 0.99}
  jam: {region: jammer, probability: 0.95}
  survey: {region: survey, probability: 0.95}
  photo: {region: photo, probability: 0.95}
  home: {region: base, probability: 0.95}
initial_belief:
  mean: [3000, 3000, 0, 0]
  covariance: {diag: [2500.0, 2500.0, 1.0, 1.0]}
formulas:
  mission: G !nofly & F (survey & F (photo & F home))
  through_jam: G !nofly & F (jam & F survey)
default_formula: mission
