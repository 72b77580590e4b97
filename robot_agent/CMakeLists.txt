# The robot: decision interface and FSM (behavior), the replay tool, the robot side of
# the teacher protocol (teacher_link, a DDS adapter), and the robot_agent program.
add_subdirectory(behavior)
add_subdirectory(replay)
add_subdirectory(teacher_link)
