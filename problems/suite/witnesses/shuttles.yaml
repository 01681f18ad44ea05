# Witnesses for shuttles.yaml (docs/suite.md); waypoints are joint configurations (x1, x2). Shuttle 1 drives
# to its tag while shuttle 2 waits at 25, backs off to 5, shuttle 2 drives to its tag, then both meet at
# the transfer station; the shift then sends shuttle 2 east to deliver and shuttle 1 home.
handover:
  via: [[20.5, 25], [5, 25], [5, 9], [14, 16.75]]
  hold: 10
shift:
  via: [[20.5, 25], [5, 25], [5, 9], [14, 16.75], [14, 28], [2, 28]]
  hold: 10
