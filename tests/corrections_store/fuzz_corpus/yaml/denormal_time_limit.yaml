name: x
attacker: {x: -0.5, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders: []
time_limit: 1e-320
seed: 1
