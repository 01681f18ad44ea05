name: mocap_lab_patrol
description: >
  Small ground robot with viscous drag (continuous-time model, discretized at 0.1 s) in a motion-capture
  lab: positions measured everywhere with about 1 cm accuracy. Patrol four stations around a table,
  a pillar and a robot arm's work cell.
workspace:
  bounds: [[0, 8], [0, 6]]
system:
  continuous: true
  A: [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -0.5, 0], [0, 0, 0, -0.5]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [0.0, 0.0, 0.02, 0.02]}
  dt: 0.1
  position: [0, 1]
  state_bounds: [null, null, [-0.8, 0.8], [-0.8, 0.8]]
  control_bounds: [[-1.0, 1.0], [-1.0, 1.0]]
controller:
  lqr: {Q: {diag: [10, 10, 1, 1]}, R: {identity: 2}}
measurement_noise:
  default: {diag: [1.0e-4, 1.0e-4]}
regions:
  obstacles:
    union:
      - {box: [[3, 5], [2.5, 3.5]]}                                   # table
      - {vertices: [[1.6, 4.3], [1.9, 4.3], [2.05, 4.55], [1.9, 4.8], [1.6, 4.8], [1.45, 4.55]]}  # pillar
      - {halfspaces: {A: [[-1, 0], [0, -1], [1, 1]], b: [-5.8, -2, 9.6]}}   # arm work cell (triangle)
  s1: {box: [[0.5, 1.0], [0.5, 1.0]]}
  s2: {box: [[6.8, 7.4], [0.3, 0.8]]}
  s3: {box: [[6.5, 7.2], [4.6, 5.3]]}
  s4: {box: [[0.6, 1.1], [5.0, 5.5]]}
propositions:
  o: {region: obstacles, probability: 0.99}
  s1: {region: s1, probability: 0.9}
  s2: {region: s2, probability: 0.95}
  s3: {region: s3, probability: 0.97}
  s4: {region: s4, probability: 0.93}
initial_belief:
  mean: [4, 1, 0, 0]
  covariance: {diag: [0.01, 0.01, 0.001, 0.001]}
formulas:
  patrol: G !o & F (s1 & F (s2 & F (s3 & F s4)))
  patrol_guarded: G !o & (!s3 U s2) & F s1 & F s3 & F (s4 & F s1)
default_formula: patrol
