name: wall-run
description: >-
  A ground robot (single integrator) shuttles along a wall (y = 0). GPS-quality fixes in open_sky up to
  x = 80, poor fixes beyond; open_sky is drawn past the workspace's edges (only the noise map uses it), so a
  belief near the wall is not charged for its tail beyond it.
workspace: {bounds: [[0, 100], [0, 20]]}
system:
  A: {identity: 2}
  B: {identity: 2}
  C: {identity: 2}
  Q: {scaled_identity: [2, 0.05]}
  dt: 1.0
  position: [0, 1]
  control_bounds: [[-1, 1], [-1, 1]]
controller: {K: [[0.3, 0], [0, 0.3]]}
measurement_noise:
  default: {scaled_identity: [2, 25.0]}
  regions: [{region: open_sky, R: {scaled_identity: [2, 0.25]}}]
regions:
  open_sky: {box: [[-10, 80], [-10, 30]]}
  goal: {box: [[70, 78], [0.2, 3.0]]}
  home: {box: [[1, 7], [0.2, 3.0]]}
propositions:
  goal: {region: goal, probability: 0.95}
  home: {region: home, probability: 0.95}
initial_belief: {mean: [2, 1.5], covariance: {scaled_identity: [2, 0.1]}}
formulas:
  reach: F goal
  shuttle: F (goal & F (home & F (goal & F home)))
default_formula: shuttle
