cdemo_add_test(NAME replay_test SOURCES replay_test.cpp LIBS cdemo_replay cdemo_formats
  LABELS robot_agent)
add_dependencies(replay_test cdemo_replay_tool)

cdemo_add_test(NAME fsm_test SOURCES fsm_test.cpp LIBS cdemo_behavior LABELS robot_agent)
cdemo_add_test(NAME trial_runner_test SOURCES trial_runner_test.cpp LIBS cdemo_agent
  LABELS robot_agent)
cdemo_add_test(NAME robot_agent_cli_test SOURCES robot_agent_cli_test.cpp
  LIBS cdemo_agent cdemo_formats nlohmann_json::nlohmann_json LABELS robot_agent)
add_dependencies(robot_agent_cli_test robot_agent)
