# Velocity-controlled (single-integrator) floor robot in a 12 m x 8 m workshop. Position only from UWB:
# poor (4 m std) everywhere except a tilted strip under the anchor array, where fixes are 6 cm with
# correlated error. Obstacles are a shelf rotated by 30 deg and a triangular pillar. Three drop-off
# points (a diamond, a hexagon, a 45-deg rotated square) to visit in order. Units: m, s.
name: uwb_workshop
description: Single integrator, rotated polygon obstacles/goals, correlated covariances, 3 ordered goals.
workspace:
  bounds: [[0, 12], [0, 8]]
system:
  A: {identity: 2}
  B: {scaled_identity: [2, 0.25]}
  C: {identity: 2}
  Q: [[0.0004, 0.0001], [0.0001, 0.0003]]
  dt: 0.25
  position: [0, 1]
  state_bounds: [null, null]
  control_bounds: [[-0.8, 0.8], [-0.8, 0.8]]
controller:
  K: [[1.6, 0.0], [0.0, 1.6]]
measurement_noise:
  default: {diag: [16.0, 16.0]}
  regions:
    - {region: uwb, R: [[0.004, 0.002], [0.002, 0.004]]}
regions:
  shelf:
    halfspaces:
      A: [[0.866, 0.5], [-0.866, -0.5], [-0.5, 0.866], [0.5, -0.866]]
      b: [7.397, -4.397, 1.614, -0.814]
  pillar:
    vertices: [[7, 3.5], [8, 5], [6.8, 5.2]]
  obstacles:
    union:
      - halfspaces:
          A: [[0.866, 0.5], [-0.866, -0.5], [-0.5, 0.866], [0.5, -0.866]]
          b: [7.397, -4.397, 1.614, -0.814]
      - vertices: [[7, 3.5], [8, 5], [6.8, 5.2]]
  uwb:
    vertices: [[1.0, 2.0], [4.0, 0.5], [11.5, 5.5], [8.5, 7.0]]
  drop1:
    vertices: [[10, 0.7], [10.8, 1.5], [10, 2.3], [9.2, 1.5]]
  drop2:
    vertices: [[10.8, 6.5], [10.4, 7.19], [9.6, 7.19], [9.2, 6.5], [9.6, 5.81], [10.4, 5.81]]
  drop3:
    halfspaces:
      A: [[0.7071, 0.7071], [-0.7071, -0.7071], [-0.7071, 0.7071], [0.7071, -0.7071]]
      b: [6.610, -5.410, 3.782, -2.582]
propositions:
  obs: {region: obstacles, probability: 0.97}
  d1: {region: drop1, probability: 0.95}
  d2: {region: drop2, probability: 0.95}
  d3: {region: drop3, probability: 0.95}
initial_belief:
  mean: [1.0, 0.8]
  covariance: [[0.09, 0.05], [0.05, 0.06]]
formulas:
  tour: G !obs & F (d1 & F (d2 & F d3))
  tour_rev: G !obs & F (d3 & F (d2 & F d1))
default_formula: tour
