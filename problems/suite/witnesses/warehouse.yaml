# Witnesses for warehouse.yaml (docs/suite.md): localize under the west anchor, take the main aisle to the
# cross-aisle, localize under the south anchor before and after the pick in aisle a, under the north anchor
# before and after the pick in aisle b, then down the cross-aisle and along the south wall to the dock.
pick:
  via: [[8, 25], [8, 20], [30, 20], [30, 9.5], [22.5, 9.5], [30, 9.5], [30, 20], [30, 30.5], [37.5, 30.5],
        [30, 30.5], [30, 20], [30, 3], [56, 2.5]]
  hold: 10
pick_a:
  via: [[8, 25], [8, 20], [30, 20], [30, 9.5], [22.5, 9.5], [30, 9.5], [30, 3], [56, 2.5]]
  hold: 10
