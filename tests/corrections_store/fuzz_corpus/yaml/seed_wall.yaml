name: wall
description: >-
  Three defenders shoulder to shoulder across the field 1 m ahead of the ball form a
  wall with its ends open on both sides; a shot is blocked and the way round is long.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 1.0, y: -0.32}
  - {x: 1.0, y: 0.0}
  - {x: 1.0, y: 0.32}
time_limit: 600
seed: 404
