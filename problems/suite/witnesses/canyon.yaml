# Witnesses for canyon.yaml (docs/suite.md): climb out of the canyon into open sky for GPS (no formula names
# it), cross above the rim, dive into the canyon west of the bridge to the pier; the survey then climbs
# back into the sky strip, crosses above the deck and descends to the camp.
inspect:
  via: [[40, 200, 135], [470, 200, 135], [470, 200, 75], [470, 200, 50], [480, 200, 30]]
  hold: 10
survey:
  via: [[40, 200, 135], [470, 200, 135], [470, 200, 75], [470, 200, 50], [480, 200, 30], [470, 200, 85],
        [950, 200, 85], [950, 200, 4]]
  hold: 40
