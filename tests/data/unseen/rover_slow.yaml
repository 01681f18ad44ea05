# An outside tester's planetary rover (round 5): 800 m site, 0.15 m/s speed limit, 0.05 m/s^2 controls, fixes only
# near three landmarks. The derived steering look-ahead used to floor at 1 % of the extent (1.6 m), which drives
# the rover at 2.4 times its speed limit, so every extension was cut and the planner failed.
name: planetary_rover
description: >
  Planetary rover, 800 m x 800 m. Visual odometry only (velocity, 2 cm/s), no global position except
  near three surveyed landmarks (orbital-image-matched rocks) where position fixes of 0.5 m are
  available within 25 m. Two craters to avoid at 0.99. Reach a 12 m sample site at 0.99, then return to
  the lander at 0.95.
workspace: {bounds: [[0, 800], [0, 800]]}
system:
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.5, 0], [0, 0.5], [1, 0], [0, 1]]
  C: {identity: 4}
  Q: {diag: [0.004, 0.004, 0.0001, 0.0001]}
  dt: 1.0
  position: [0, 1]
  state_bounds: [null, null, [-0.15, 0.15], [-0.15, 0.15]]
  control_bounds: [[-0.05, 0.05], [-0.05, 0.05]]
controller: {lqr: {Q: {identity: 4}, R: {scaled_identity: [2, 10]}}}
measurement_noise:
  default: {diag: [1.0e+6, 1.0e+6, 0.0004, 0.0004]}
  regions:
    - {region: lm1, R: {diag: [0.25, 0.25, 0.0004, 0.0004]}}
    - {region: lm2, R: {diag: [0.25, 0.25, 0.0004, 0.0004]}}
    - {region: lm3, R: {diag: [0.25, 0.25, 0.0004, 0.0004]}}
regions:
  lm1: {box: [[275, 325], [175, 225]]}
  lm2: {box: [[575, 625], [475, 525]]}
  lm3: {box: [[125, 175], [575, 625]]}
  craters:
    union:
      - {vertices: [[380, 300], [440, 320], [460, 380], [420, 430], [360, 410], [340, 350]]}
      - {box: [[600, 700], [600, 680]]}
  site: {box: [[644, 656], [544, 556]]}
  lander: {box: [[90, 110], [90, 110]]}
propositions:
  craters: {region: craters, probability: 0.99}
  site: {region: site, probability: 0.99}
  lander: {region: lander, probability: 0.95}
initial_belief: {mean: [100, 100, 0, 0], covariance: {diag: [1, 1, 0.0001, 0.0001]}}
formulas:
  sample: G !craters & F site
  sample_return: G !craters & F (site & F lander)
default_formula: sample_return
