# A beacon gives good position fixes in a strip; the goal needs a fix first. A path that grazes the beacon's
# top edge gets a fix under the paper's noise rule (R at the nominal mean) though many runs are outside.
name: grazing
workspace: {bounds: [[0, 40], [0, 30]]}
system:
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  Q: {diag: [0.002, 0.002, 0.001, 0.001]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-2, 2], [-2, 2]]
  control_bounds: [[-1, 1], [-1, 1]]
controller: {lqr: {Q: {identity: 4}, R: {identity: 2}}}
measurement_noise:
  default: {diag: [1.0e+4, 1.0e+4, 0.01, 0.01]}
  regions: [{region: beacon, R: {diag: [0.05, 0.05, 0.01, 0.01]}}]
regions:
  beacon: {box: [[10, 24], [0, 14]]}
  goal: {box: [[32, 38], [17, 23]]}
propositions:
  goal: {region: goal, probability: 0.95}
initial_belief: {mean: [4, 20, 0, 0], covariance: {diag: [4, 4, 0.01, 0.01]}}
formulas: {reach: F goal}
