name: offset_start
description: >-
  The ball starts off centre near the right touch line, with one defender on the line
  to the goal; the goal is seen at a sharp angle.
attacker: {x: -1.2, y: -1.2, heading: 0.3}
ball: {x: -0.7, y: -1.1}
defenders:
  - {x: 0.3, y: -0.8}
  - {x: 1.2, y: 0.5}
  - {x: 1.8, y: -0.4}
time_limit: 600
seed: 707
