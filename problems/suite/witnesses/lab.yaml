# Witnesses for lab.yaml (docs/suite.md): round the room counter-clockwise from the balance; `both` goes to
# the balance first, then round the island's south side to the microscope.
run:
  via: [[1.5, 1.5], [8.5, 1.5], [8.5, 6.5], [5, 8.6], [1.6, 6.6]]
  hold: 10
both:
  via: [[1.5, 1.5], [7, 3], [8.5, 6.5]]
  hold: 10
