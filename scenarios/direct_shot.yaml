name: direct_shot
description: >-
  Defenders stand wide of the shot line, but one is close enough to a goal-flagged
  slot that Algorithm 1 still calls the path blocked; the direct shot is right.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 1.0, y: 0.42}
  - {x: 1.4, y: -0.75}
  - {x: 2.3, y: 1.1}
time_limit: 600
seed: 808
