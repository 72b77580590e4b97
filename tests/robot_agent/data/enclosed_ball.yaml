name: enclosed
description: >-
  The ball inside a ring of eight defenders: no robot can reach it.
attacker: {x: -1.5, y: 0.0, heading: 0.0}
ball: {x: 0.5, y: 0.0}
defenders:
  - {x: 0.870, y: 0.153}
  - {x: 0.653, y: 0.370}
  - {x: 0.347, y: 0.370}
  - {x: 0.130, y: 0.153}
  - {x: 0.130, y: -0.153}
  - {x: 0.347, y: -0.370}
  - {x: 0.653, y: -0.370}
  - {x: 0.870, y: -0.153}
time_limit: 120
seed: 7
