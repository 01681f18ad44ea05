# Witnesses for harbour.yaml: waypoints that `simba steer` turns into a verified plan (docs/suite.md).
# Both go north to the lighthouse radar first (the formulas do not name it), then through the gate.
dock:
  via: [[11, 17], [15, 10], [25, 10], [36, 4]]
  hold: 10
refuel:
  via: [[11, 17], [15, 10], [25, 10], [31, 17.5], [34, 17.5], [36, 4]]
  hold: 10
