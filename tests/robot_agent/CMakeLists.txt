cdemo_add_test(NAME replay_test SOURCES replay_test.cpp LIBS cdemo_replay cdemo_formats
  LABELS robot_agent)
add_dependencies(replay_test cdemo_replay_tool)
