name: case3
description: >-
  A direct shot is blocked from the start and the defenders stand symmetrically
  about the line to the goal, so neither dribbling side is better.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.7, y: 0.0}
  - {x: 1.5, y: 0.65}
  - {x: 1.5, y: -0.65}
time_limit: 600
seed: 303
