name: dpv_wreck_survey
description: >
  Diver propulsion vehicle (3D double integrator, z up, surface at z=0) surveying a wreck.
  Position fixes (USBL/GPS) only in the near-surface layer z > -5; a pressure depth sensor
  and a DVL (velocity) work everywhere. Start at 15 m depth after a dive with a 3 m position spread.
workspace:
  bounds: [[0, 100], [0, 60], [-40, 0]]
system:
  A: [[1,0,0,1,0,0],[0,1,0,0,1,0],[0,0,1,0,0,1],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]
  B: [[0.5,0,0],[0,0.5,0],[0,0,0.5],[1,0,0],[0,1,0],[0,0,1]]
  C: {identity: 6}
  Q: {diag: [0.01, 0.01, 0.002, 0.004, 0.004, 0.002]}
  dt: 1.0
  position: [0, 1, 2]
  state_bounds: [null, null, null, [-1.5, 1.5], [-1.5, 1.5], [-1.0, 1.0]]
  control_bounds: [[-0.4, 0.4], [-0.4, 0.4], [-0.3, 0.3]]
controller:
  lqr: {Q: {identity: 6}, R: {scaled_identity: [3, 2.0]}}
measurement_noise:
  # x, y: no fix at depth (dead reckoning only); z: pressure sensor; velocities: DVL
  default: {diag: [400.0, 400.0, 0.01, 0.01, 0.01, 0.01]}
  regions:
    - {region: fix_layer, R: {diag: [0.25, 0.25, 0.01, 0.01, 0.01, 0.01]}}
regions:
  fix_layer: {box: [[0, 100], [0, 60], [-5, 0]]}
  # a ridge (triangular prism) from the seabed up to 20 m depth, as a convex hull of 6 points
  ridge:
    vertices: [[40, 10, -40], [52, 10, -40], [46, 10, -20], [40, 50, -40], [52, 50, -40], [46, 50, -20]]
  # a rock beside the wreck with a sloping top, as half-spaces
  rock:
    halfspaces:
      A: [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, -1], [0.5, 0, 1]]
      b: [65, -60, 42, -18, 40, 8.5]
  obstacles: {union: [{vertices: [[40, 10, -40], [52, 10, -40], [46, 10, -20], [40, 50, -40], [52, 50, -40], [46, 50, -20]]},
                      {halfspaces: {A: [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, -1], [0.5, 0, 1]],
                                    b: [65, -60, 42, -18, 40, 8.5]}}]}
  wreck: {box: [[68, 80], [25, 35], [-34, -28]]}
  mooring:
    vertices: [[15, 45, -28], [23, 45, -28], [19, 52, -28], [15, 45, -22], [23, 45, -22], [19, 52, -22], [19, 47, -30]]
  buoy: {box: [[84, 96], [4, 16], [-3, 0]]}
propositions:
  o: {region: obstacles, probability: 0.97}
  wreck: {region: wreck, probability: 0.95}
  mooring: {region: mooring, probability: 0.9}
  buoy: {region: buoy, probability: 0.95}
initial_belief:
  mean: [10, 30, -15, 0, 0, 0]
  covariance: {diag: [9.0, 9.0, 0.04, 0.01, 0.01, 0.01]}
formulas:
  survey: G !o & F wreck & F (buoy)
  sequence: G !o & F (mooring & F (wreck & F buoy))
default_formula: survey
