# Witnesses for auv.yaml (docs/suite.md): climb to the surface for a GPS fix (no formula names it), cross at
# the surface to above the wellhead, dive into the manifold's slot; the mission then climbs above the
# structures, crosses at 12 m (bottom lock) to the valve, dives to it and climbs to the ship.
inspect:
  via: [[30, 60, 39.5], [93, 55, 39.5], [93, 55, 12], [93, 55, 4]]
  hold: 10
mission:
  via: [[30, 60, 39.5], [93, 55, 39.5], [93, 55, 12], [93, 55, 4], [93, 55, 12], [153, 23, 12], [153, 23, 3],
        [153, 23, 12], [184, 104, 39]]
  hold: 10
