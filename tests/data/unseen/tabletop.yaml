name: tabletop
description: >
  Planar puck robot on a 2 m x 1 m table, velocity-commanded (single integrator), tracked by an overhead
  camera (1 cm noise); the arm of a fixed manipulator occludes part of the table (10 cm noise there).
  Visit pick-up a, station b and home c in order, never touching the fixture o.
workspace: {bounds: [[0, 2], [0, 1]]}
system:
  A: {identity: 2}
  B: [[0.05, 0], [0, 0.05]]
  C: {identity: 2}
  Q: {diag: [1.0e-6, 1.0e-6]}
  dt: 0.05
  position: [0, 1]
  state_bounds: [null, null]
  control_bounds: [[-0.25, 0.25], [-0.25, 0.25]]
controller: {K: [[4, 0], [0, 4]]}
measurement_noise:
  default: {diag: [1.0e-4, 1.0e-4]}
  regions:
    - region: shadow
      R: {diag: [0.01, 0.01]}
regions:
  a: {vertices: [[0.20, 0.70], [0.32, 0.66], [0.36, 0.78], [0.27, 0.88], [0.17, 0.82]]}
  b: {vertices: [[0.95, 0.08], [1.12, 0.10], [1.02, 0.24]]}
  c: {vertices: [[1.70, 0.60], [1.88, 0.62], [1.86, 0.80], [1.72, 0.78]]}
  fixture: {vertices: [[0.90, 0.45], [1.05, 0.42], [1.15, 0.52], [1.12, 0.68], [0.97, 0.70], [0.88, 0.58]]}
  shadow: {vertices: [[1.25, 0.30], [1.55, 0.30], [1.60, 0.95], [1.30, 0.95]]}
propositions:
  a: {region: a, probability: 0.99}
  b: {region: b, probability: 0.99}
  c: {region: c, probability: 0.99}
  o: {region: fixture, probability: 0.99}
initial_belief:
  mean: [0.10, 0.10]
  covariance: {diag: [1.0e-4, 1.0e-4]}
formulas:
  seq: G !o & F (a & F (b & F c))
  strict: G !o & (!b U a) & (!c U b) & F c
default_formula: seq
