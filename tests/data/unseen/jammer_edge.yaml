# An outside tester's strip (round 4): a 1.6 m corridor between a wall and a GPS jammer whose fixes are much worse
# than the default; no region measures better. Feasible (a steered plan holds) when the path keeps about 3
# standard deviations from the jammer, where the gated rule keeps the default R.
name: jammer_edge
description: >
  Ground robot driving a 0.8 m strip between a wall (below) and a GPS jammer's zone (above, much
  worse fixes: the jammer is not an obstacle, just bad for sensing). Double integrator, dt = 0.2 s,
  1 m/s. GPS 0.35 m everywhere else. A 0.9 m goal pad at the corridor's exit.
workspace: {bounds: [[0, 30], [0, 20]]}
system:
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: {identity: 4}
  Q: {diag: [0.003, 0.003, 0.002, 0.002]}
  dt: 0.2
  position: [0, 1]
  state_bounds: [null, null, [-1, 1], [-1, 1]]
  control_bounds: [[-1, 1], [-1, 1]]
controller: {lqr: {Q: {diag: [1, 1, 1, 1]}, R: {identity: 2}}}
measurement_noise:
  default: {diag: [0.12, 0.12, 0.02, 0.02]}
  regions:
    - region: jammer
      R: {diag: [100, 100, 4, 4]}
regions:
  jammer: {box: [[2, 28], [10.1, 21]]}
  wall: {box: [[2, 28], [0, 8.5]]}
  goal: {box: [[28.5, 29.4], [8.6, 9.5]]}
propositions:
  wall: {region: wall, probability: 0.9}
  goal: {region: goal, probability: 0.9}
initial_belief: {mean: [1, 9.2, 0, 0], covariance: {diag: [0.04, 0.04, 0.001, 0.001]}}
formulas:
  through: G !wall & F goal
default_formula: through
