# Witnesses for rover.yaml (docs/suite.md): the north beacon area, the notch, the far beacon, the site; the
# return drives back past the far beacon and through the notch to the base.
sample:
  via: [[340, 860], [450, 650], [550, 650], [725, 725], [900, 500]]
  hold: 10
sample_return:
  via: [[340, 860], [450, 650], [550, 650], [725, 725], [900, 500], [725, 725], [550, 650], [450, 650],
        [100, 500]]
  hold: 10
