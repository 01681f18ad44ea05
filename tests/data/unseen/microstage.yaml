# XY micro-positioning stage (50 mm x 50 mm travel) under an overview camera (100 um std) with a
# microscope whose 6 mm field of view gives 2 um fixes. Damped double integrator in continuous time
# (voice-coil actuators, damping 2 /s), discretized at 0.1 s. Pick a part from the tray, then insert it
# into a 60 um socket outside the microscope's field of view, never touching the two clamps.
# Units: metres, seconds.
name: microstage
description: Millimetre-scale stage, continuous-time damped double integrator, microscope sensing region.
workspace:
  bounds: [[0.0, 0.05], [0.0, 0.05]]
system:
  continuous: true
  A: [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -2, 0], [0, 0, 0, -2]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  Q: {diag: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}
  dt: 0.1
  position: [0, 1]
  state_bounds: [null, null, [-0.004, 0.004], [-0.004, 0.004]]
  control_bounds: [[-0.02, 0.02], [-0.02, 0.02]]
controller:
  lqr: {Q: {diag: [1, 1, 0.01, 0.01]}, R: {diag: [0.01, 0.01]}}
measurement_noise:
  default: {diag: [1.0e-8, 1.0e-8]}
  regions:
    - {region: scope, R: {diag: [4e-12, 4e-12]}}
regions:
  scope: {box: [[0.030, 0.036], [0.020, 0.026]]}
  tray: {box: [[0.005, 0.006], [0.040, 0.041]]}
  socket: {box: [[0.040, 0.04002], [0.010, 0.01002]]}
  clamps:
    union:
      - {box: [[0.018, 0.022], [0.0, 0.030]]}
      - {box: [[0.036, 0.050], [0.030, 0.034]]}
propositions:
  pick: {region: tray, probability: 0.9}
  place: {region: socket, probability: 0.9}
  clamp: {region: clamps, probability: 0.99}
initial_belief:
  mean: [0.025, 0.045, 0, 0]
  covariance: {diag: [2.5e-7, 2.5e-7, 1.0e-10, 1.0e-10]}
formulas:
  assemble: G !clamp & F (pick & F place)
default_formula: assemble
