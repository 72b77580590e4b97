name: corridor
description: >-
  Two defenders on each side of the centre line leave a straight corridor 0.5 m wide
  towards the goal, with a third guarding the goal mouth slightly to the left.
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.8, y: 0.4}
  - {x: 0.8, y: -0.4}
  - {x: 2.5, y: 0.25}
time_limit: 600
seed: 909
