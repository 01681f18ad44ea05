name: rail-mast-cart
description: >-
  Rail-mounted inspection cart (x along a 30 m rail, double integrator) carrying a telescoping camera
  mast (h, 0-3 m, single integrator). Wheel odometry gives a poor x, the mast encoder a good h; RFID tags
  between x = 3 and 9 give an exact x fix. An overhead pipe crosses the rail at x 14-17 above h = 1.6,
  so the mast must come down to pass under it. Task: inspect a valve at mast height, then the pump.
workspace: {bounds: [[0, 30], [0, 3]]}
system:
  A: [[1, 0.2, 0], [0, 1, 0], [0, 0, 1]]
  B: [[0.02, 0], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0], [0, 0, 1]]
  Q: {diag: [0.0005, 0.0004, 0.0001]}
  dt: 0.2
  position: [0, 2]
  state_bounds: [null, [-1.2, 1.2], null]
  control_bounds: [[-1.0, 1.0], [-0.5, 0.5]]
controller: {lqr: {Q: {diag: [2, 1, 2]}, R: {identity: 2}}}
measurement_noise:
  default: {diag: [0.8, 0.0025]}
  regions: [{region: tags, R: {diag: [0.004, 0.0025]}}]
regions:
  tags: {box: [[3, 9], [0, 3]]}
  pipe: {box: [[14, 17], [1.6, 3]]}
  valve: {box: [[10, 12.5], [2.0, 2.8]]}
  pump: {box: [[24, 27], [2.2, 3]]}
propositions:
  pipe: {region: pipe, probability: 0.97}
  valve: {region: valve, probability: 0.95}
  pump: {region: pump, probability: 0.95}
initial_belief: {mean: [1.0, 0.0, 0.5], covariance: {diag: [0.3, 0.01, 0.01]}}
formulas:
  inspect: G !pipe & F (valve & F pump)
  pump_only: G !pipe & F pump
default_formula: inspect
