# Witnesses for maze.yaml (docs/suite.md). Both leave the dock through the west door and take fixes at the
# middle strip's west tag and in the corridor north of the pillar before the north-east door; the way from
# b down to c goes through the north-east and south-east doors, the tour returns to the dock through the
# gap between the south rooms. The tour goes from a to b through the middle strip, not the shorter north
# strip (that way the spread outgrows the north-east door).
b_then_c:
  via: [[2, 5], [2, 9], [3, 11], [10, 12], [17, 12], [17, 15], [17, 16.3], [17, 15], [17, 12], [18, 8.5],
        [18, 5], [16.5, 2.75]]
  hold: 5
tour:
  via: [[2, 5], [2, 9], [3, 11], [3, 15], [3.5, 17.2], [3, 15], [3, 11], [10, 12], [17, 12], [17, 15],
        [17, 16.3], [17, 15], [17, 12], [18, 8.5], [18, 5], [16.5, 2.75], [12, 5.25], [8, 5.25], [3, 3]]
  hold: 5
