name: case1
description: >-
  Two defenders on the centre circle leave a narrow but passable corridor towards
  the goal; the third stands at the penalty mark's x and the left penalty box
  corner's y.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.559, y: 0.28}
  - {x: 0.559, y: -0.28}
  - {x: 1.2, y: 1.125}
time_limit: 600
seed: 101
