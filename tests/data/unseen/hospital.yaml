# Hospital delivery robot on a 30 m x 20 m floor: a central corridor with ceiling cameras (3 cm fixes),
# rooms on both sides where only Wi-Fi localization (1 m) is available; wheel odometry gives velocity
# everywhere. The robot starts at its dock, must fetch medicine at the pharmacy counter before it may pass
# through the ICU, must be disinfected before entering the isolation ward, stays in the ward for at least
# two consecutive steps, and returns to the dock. Double integrator, dt = 0.5 s. Units: m, s.
name: hospital
description: Indoor delivery with Until / next / implication tasks over six propositions.
workspace:
  bounds: [[0, 30], [0, 20]]
system:
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: {identity: 4}
  Q: {diag: [0.0001, 0.0001, 0.0001, 0.0001]}
  dt: 0.5
  position: [0, 1]
  state_bounds: [null, null, [-1, 1], [-1, 1]]
  control_bounds: [[-0.5, 0.5], [-0.5, 0.5]]
controller:
  lqr: {Q: {diag: [1, 1, 0.5, 0.5]}, R: {diag: [2, 2]}}
measurement_noise:
  default: {diag: [1.0, 1.0, 0.0025, 0.0025]}
  regions:
    - {region: cameras, R: {diag: [0.001, 0.001, 0.0025, 0.0025]}}
regions:
  walls:
    union:
      - {box: [[0, 3], [7.5, 8]]}
      - {box: [[5, 13], [7.5, 8]]}
      - {box: [[15, 23], [7.5, 8]]}
      - {box: [[25, 30], [7.5, 8]]}
      - {box: [[0, 6], [12, 12.5]]}
      - {box: [[8, 16], [12, 12.5]]}
      - {box: [[18, 26], [12, 12.5]]}
      - {box: [[28, 30], [12, 12.5]]}
      - {box: [[10, 10.5], [0, 7.5]]}
      - {box: [[20, 20.5], [0, 7.5]]}
      - {box: [[10, 10.5], [12.5, 20]]}
      - {box: [[20, 20.5], [12.5, 20]]}
  cameras: {box: [[0, 30], [8.5, 11.5]]}
  pharmacy_counter: {box: [[1, 4], [1, 3]]}
  icu_room: {box: [[10.5, 20], [0, 7.5]]}
  disinfection: {box: [[26, 29], [1, 4]]}
  isolation_ward: {box: [[11.5, 19], [14, 19]]}
  dock_pad: {box: [[1, 3], [16, 19]]}
propositions:
  wall: {region: walls, probability: 0.97}
  pharmacy: {region: pharmacy_counter, probability: 0.95}
  icu: {region: icu_room, probability: 0.95}
  disinfect: {region: disinfection, probability: 0.95}
  ward: {region: isolation_ward, probability: 0.95}
  dock: {region: dock_pad, probability: 0.95}
initial_belief:
  mean: [2, 17.5, 0, 0]
  covariance: {diag: [0.01, 0.01, 0.001, 0.001]}
formulas:
  deliver: G !wall & (!ward U disinfect) & (!icu U pharmacy) & F (pharmacy & F (ward & X ward & F dock))
  implies: G !wall & F pharmacy & G (pharmacy -> F (ward & F dock)) & (disinfect R !ward) & (!icu W pharmacy)
  nested: G !wall & F (pharmacy & X (!pharmacy U (disinfect & F (ward & N (ward & F dock)))))
default_formula: deliver
