name: case2
description: >-
  A direct shot is blocked from the start; the defenders stand asymmetrically so
  that dribbling left, towards the defender farther away, pays; after one dribble to
  the left a shot is clear, although Algorithm 1 still judges it blocked.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.7, y: -0.05}
  - {x: 0.85, y: -0.45}
  - {x: 1.52, y: 0.65}
time_limit: 600
seed: 202
