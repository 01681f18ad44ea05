name: shaft
description: A 3D single-integrator inspection drone in a 20 m x 20 m x 60 m mine shaft; ultra-wideband anchors give fixes only in the top 10 m and in a lit chamber halfway down.
workspace:
  bounds: [[0, 20], [0, 20], [0, 60]]
system:
  dt: 1.0
  A: {identity: 3}
  B: {identity: 3}
  C: {identity: 3}
  Q: {scaled_identity: [3, 0.01]}
  position: [0, 1, 2]
  state_bounds: [null, null, null]
  control_bounds: [[-1, 1], [-1, 1], [-1, 1]]
controller:
  K: {scaled_identity: [3, 0.5]}
measurement_noise:
  default: {scaled_identity: [3, 16.0]}
  regions:
    - {region: top, R: {scaled_identity: [3, 0.04]}}
    - {region: chamber, R: {scaled_identity: [3, 0.09]}}
regions:
  top: {box: [[0, 20], [0, 20], [50, 60]]}
  chamber: {box: [[0, 8], [0, 8], [26, 32]]}
  beam:
    union:
      - {box: [[6, 20], [9, 11], [38, 40]]}
      - {box: [[0, 14], [9, 11], [18, 20]]}
  valve: {box: [[14, 18], [14, 18], [4, 8]]}
propositions:
  beam: {region: beam, probability: 0.99}
  valve: {region: valve, probability: 0.95}
  chamber: {region: chamber, probability: 0.9}
initial_belief:
  mean: [10, 10, 55]
  covariance: {scaled_identity: [3, 0.25]}
formulas:
  reach: "G !beam & F valve"
  via: "G !beam & F (chamber & F valve)"
