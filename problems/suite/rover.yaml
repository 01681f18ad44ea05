# Long traverse of a planetary-analogue rover across 1 km of desert: pass a ridge through its only 20 m
# notch and reach a 20 m sample site, each with probability 0.99. The rover's wheel odometry measures its
# velocity; its position comes only from radio beacons, and the field has four beacon areas of which only
# some help:
#   relay   a large area south of the start covered by a distant relay, but only a 30 m fix: it shrinks
#           the 15 m start spread to about 3 m at best, and the 370 m from there to the notch undo that
#           (about 4.2 m at the notch, where passing needs a spread below about 3.9 m: 2.58 sigma in each
#           10 m half);
#   marker  a surveyed marker with a 1 m fix right on the way to the notch, but only 16 m across: a
#           belief is inside it with probability 1 - gate only if its spread is already below about
#           2.3 m, which the relay cannot give, so it never helps;
#   north   a 2 m beacon area 120 m across, 350 m north of the start and off the direct route: the one
#           that makes the notch passable (spread about 2.3 m there);
#   far     a 2 m beacon beyond the ridge: on the wrong side for the notch, but the site (which needs a
#           spread below about 3.5 m) is 700 m of driving from the north area, too far without it.
# So `sample` needs two detours no formula names (north, then far); `sample_return` drives the notch twice.
# The steering look-ahead is 12 m, so that the rover cruises at about 1.8 m/s. Units: metres, seconds;
# dt = 2 s.
name: rover
description: >-
  2D rover (double integrator, dt = 2 s) on a 1 km x 1 km field: velocity from odometry, position fixes only
  in four beacon areas (one mediocre, one too small, one beyond the ridge, one useful off the route);
  pass a 20 m notch in a ridge with probability 0.99 and reach the sample site.
workspace:
  bounds: [[0, 1000], [0, 1000]]
system:
  # state [px, py, vx, vy] (m, m/s), control [ax, ay] (m/s^2); double integrator, dt = 2 s
  A: [[1, 0, 2, 0], [0, 1, 0, 2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[2, 0], [0, 2], [2, 0], [0, 2]]
  C: {identity: 4}
  # terrain: 0.2 m of position and 0.1 m/s of velocity per step
  Q: {diag: [0.04, 0.04, 0.01, 0.01]}
  dt: 2.0
  position: [0, 1]
  # top speed 2 m/s per axis, 0.25 m/s^2 per axis
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-0.25, 0.25], [-0.25, 0.25]]
controller:
  lqr: {Q: {diag: [1, 1, 10, 10]}, R: {scaled_identity: [2, 100.0]}}
measurement_noise:
  # odometry: velocity to 0.1 m/s; no position fix
  default: {diag: [1.0e+8, 1.0e+8, 0.01, 0.01]}
  regions:
    - {region: marker, R: {diag: [1.0, 1.0, 0.01, 0.01]}}
    - {region: north, R: {diag: [4.0, 4.0, 0.01, 0.01]}}
    - {region: far, R: {diag: [4.0, 4.0, 0.01, 0.01]}}
    - {region: relay, R: {diag: [900.0, 900.0, 0.01, 0.01]}}
regions:
  # the ridge: 40 m thick, its notch at y = 640..660
  ridge:
    union:
      - {box: [[480, 520], [0, 640]]}
      - {box: [[480, 520], [660, 1000]]}
  relay: {box: [[50, 350], [0, 300]]}
  marker: {box: [[292, 308], [642, 658]]}
  far: {box: [[650, 800], [650, 800]]}
  north: {box: [[280, 400], [800, 920]]}
  site: {box: [[890, 910], [490, 510]]}
  base: {box: [[60, 140], [460, 540]]}
propositions:
  ridge: {region: ridge, probability: 0.99}
  site: {region: site, probability: 0.99}
  base: {region: base, probability: 0.95}
initial_belief:
  # just landed, at rest: a 15 m position spread
  mean: [100, 500, 0, 0]
  covariance: {diag: [225, 225, 0.01, 0.01]}
formulas:
  sample: G !ridge & F site
  sample_return: G !ridge & F (site & F base)
default_formula: sample
planner:
  time_limit: 60
  guide_time: 1.0
  search_time: 4.0
  guide_radius: 60.0
  steer_lookahead: 12.0
