tau: 0.9
tau: 0.5
