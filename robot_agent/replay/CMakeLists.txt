# The replay tool: "why did the robot do that?"
add_library(cdemo_replay STATIC src/replay.cpp src/session_replay.cpp)
target_include_directories(cdemo_replay PUBLIC include)
target_link_libraries(cdemo_replay PUBLIC cdemo_core cdemo_formats cdemo_session
  PRIVATE cdemo_warnings)

add_executable(cdemo_replay_tool src/main.cpp)
set_target_properties(cdemo_replay_tool PROPERTIES OUTPUT_NAME cdemo_replay)
target_link_libraries(cdemo_replay_tool PRIVATE cdemo_replay cdemo_util CLI11::CLI11 cdemo_warnings)
