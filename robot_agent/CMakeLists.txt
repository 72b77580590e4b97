# The robot: hardware interfaces, the simulated backend, the behaviour (decision
# interface and FSM), the replay tool, the robot side of the teacher protocol
# (teacher_link, a DDS adapter), the trial runner, the robot_agent program and the
# robustness sweep (cdemo_sweep).
add_subdirectory(hardware)
add_subdirectory(sim_backend)
add_subdirectory(behavior)
add_subdirectory(replay)
add_subdirectory(teacher_link)
add_subdirectory(trials)
add_subdirectory(app)
add_subdirectory(sweep)
add_subdirectory(model)
