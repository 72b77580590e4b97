gamma: 0.5
k: 5.0
tau: 0.9
slot_count: 15
max_range_m: 4.0
neighbour_weights: [0.25, 0.5, 0.25]
exponent: squared
goal_slot_counting: twice
goal_slot_rule: contains_goal_centre
slot_replay: absolute
foul_memory: false
