name: cluster
description: >-
  All three defenders clustered on the right half in front of the goal; the left
  half is open, so the direct line is blocked but a left dribble frees it.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 1.3, y: -0.1}
  - {x: 1.6, y: -0.45}
  - {x: 1.9, y: 0.05}
time_limit: 600
seed: 505
