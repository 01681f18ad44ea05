# Steered witnesses of the thin-fix problems: problems written from docs/problem-format.md by a user outside
# the planner's code, whose only good-measurement regions are 4-6 standard deviations of the arriving belief
# wide (tests/test_thin_fix.py). Each witness holds under the planned allocation and fails at the fixed
# reference gate (1 - p_max) / 20.
#
# Per problem file:
#   formula        the formula name (each file's default_formula)
#   waypoints      the --via points, in order (workspace coordinates); the writer waited at a beacon with extra
#                  nearby waypoints and a small --tolerance
#   dwell          per waypoint, the writer's judgement of the steps to wait there (0: none), for
#                  `--via X,Y@STEPS`; the waypoints alone already wait
#   tolerance      the --tolerance of the witness (null: the default, one step's reach)
#   hold           the --hold of the witness
#   smallest_gate  the smallest fixed measurement_noise.gate (of 0.01, 0.02, 0.03, and 0.003-0.005 for
#                  orchard_rtk) with which the witness holds
#   allocated      false where the witness needs more than the allocation's largest share (1/2) of the budget
#                  at one step: office_door's needs a gate of 0.02 of its budget 0.03; the planner still
#                  solves the problem by another route (docs/results/thin-fix)
#
# Reproduce one:
#   simba steer ../office_door.yaml --via 10,5 --via 10.6,5 --via 17,5 --tolerance 0.05 -o w.json
#   simba check ../office_door.yaml w.json --monte-carlo 5000

lighthouse_gap.yaml:
  formula: reach
  waypoints: [[20, 20.5], [20, 15], [20, 10.5]]
  dwell: [6, 0, 0]
  tolerance: null
  hold: 0
  smallest_gate: 0.01

office_door.yaml:
  formula: deliver
  waypoints: [[10, 5], [10.6, 5], [17, 5]]
  dwell: [6, 0, 0]
  tolerance: 0.05
  hold: 0
  smallest_gate: 0.02
  allocated: false

harbour_lighthouse.yaml:
  formula: round_trip
  waypoints: [[27, 28], [28, 28], [28.5, 23.6], [34, 23.6], [47, 14], [36, 28], [35, 28], [34, 23.6],
              [28, 23.6], [6, 6]]
  dwell: [4, 0, 0, 0, 0, 4, 0, 0, 0, 0]
  tolerance: 0.3
  hold: 0
  smallest_gate: 0.01

drone_window.yaml:
  formula: through_window
  waypoints: [[8, 5, 2.775], [10, 5, 2.775], [17, 5, 2.8]]
  dwell: [6, 0, 0]
  tolerance: null
  hold: 8
  smallest_gate: 0.02

orchard_rtk.yaml:
  formula: sample_tree
  waypoints: [[15.55, 10], [15.9, 10], [24.5, 10]]
  dwell: [8, 0, 0]
  tolerance: 0.05
  hold: 5
  smallest_gate: 0.004      # 0.003 never admits the fix; 0.005 works; 0.01, 0.02, 0.03 charge too much for 0.99

auv_cage.yaml:
  formula: inspect_return
  waypoints: [[14, 10, -10], [14.3, 10, -10], [25.5, 10, -10], [3, 10, -10]]
  dwell: [4, 0, 0, 0]
  tolerance: 0.1
  hold: 0
  smallest_gate: 0.02

agv_camera_spot.yaml:
  formula: charge
  waypoints: [[12.2, 8], [11.9, 8.15], [11.9, 7.85], [12.1, 8], [16.8, 8]]
  dwell: [8, 0, 0, 0, 0]
  tolerance: 0.1
  hold: 2
  smallest_gate: 0.03
