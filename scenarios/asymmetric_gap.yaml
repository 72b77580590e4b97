name: asymmetric_gap
description: >-
  A wide gap on the left and a narrow one on the right of a central defender; the
  hand-coded smoothing of Algorithm 2 sees both, the wide one pays.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.9, y: 0.0}
  - {x: 1.2, y: -0.55}
  - {x: 2.2, y: 1.3}
time_limit: 600
seed: 606
