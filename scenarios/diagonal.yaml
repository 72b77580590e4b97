name: diagonal
description: >-
  Defenders on a diagonal from front left to back right; dribbling right into the
  open side then shooting past the last defender is quickest.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.7, y: 0.35}
  - {x: 1.4, y: 0.0}
  - {x: 2.1, y: -0.35}
time_limit: 600
seed: 1010
