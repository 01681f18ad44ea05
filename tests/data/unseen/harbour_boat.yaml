name: harbour_boat
description: >
  Small electric survey boat in a 120 m x 80 m harbour basin, modelled in continuous time with linear
  hydrodynamic damping. GPS with correlated east/north error everywhere; a quay lidar gives fixes near
  the berth. A rotated breakwater and a rock must be avoided.
workspace: {bounds: [[0, 120], [0, 80]]}
system:
  continuous: true
  A: [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -0.4, 0], [0, 0, 0, -0.4]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [0.005, 0.005, 0.02, 0.02]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-0.6, 0.6], [-0.6, 0.6]]
controller: {lqr: {Q: {diag: [1, 1, 2, 2]}, R: {identity: 2}}}
measurement_noise:
  default: [[4.0, 1.2], [1.2, 2.5]]
  regions:
    - region: lidar
      R: [[0.04, 0.015], [0.015, 0.03]]
regions:
  breakwater:
    halfspaces:
      A: [[0.8660254, 0.5], [-0.8660254, -0.5], [-0.5, 0.8660254], [0.5, -0.8660254]]
      b: [91.96, -51.96, 7.64, -1.64]
  rock:
    halfspaces:
      A: [[-1, 0], [0, -1], [1, 1]]
      b: [-85, -25, 125]
  obstacles:
    union:
      - halfspaces:
          A: [[0.8660254, 0.5], [-0.8660254, -0.5], [-0.5, 0.8660254], [0.5, -0.8660254]]
          b: [91.96, -51.96, 7.64, -1.64]
      - halfspaces:
          A: [[-1, 0], [0, -1], [1, 1]]
          b: [-85, -25, 125]
  berth: {box: [[104, 110], [64, 68]]}
  charger: {box: [[15, 27], [62, 72]]}
  lidar: {box: [[88, 120], [50, 80]]}
propositions:
  o: {region: obstacles, probability: 0.95}
  dock: {region: berth, probability: 0.95}
  charge: {region: charger, probability: 0.95}
initial_belief:
  mean: [10, 10, 0, 0]
  covariance: {diag: [1.0, 1.0, 0.01, 0.01]}
formulas:
  dock_then_any: (!o U dock) & F charge
  charge_first: G !o & (!dock U charge) & F dock
default_formula: dock_then_any
