# The robot_agent program: modes, trial runner, results.
add_library(cdemo_agent STATIC src/agent_app.cpp src/report.cpp
  src/trial_result_publisher.cpp src/world_truth_publisher.cpp src/status_command.cpp src/trace_writer.cpp)
target_include_directories(cdemo_agent PUBLIC include)
target_link_libraries(cdemo_agent
  PUBLIC cdemo_trial_runner cdemo_behavior cdemo_sim cdemo_vision cdemo_dds nlohmann_json::nlohmann_json
  PRIVATE cdemo_sim_backend cdemo_teacher_link cdemo_store_client cdemo_plot cdemo_formats
          cdemo_util cdemo_warnings)

add_executable(robot_agent src/main.cpp)
target_link_libraries(robot_agent PRIVATE cdemo_agent cdemo_util CLI11::CLI11 cdemo_warnings)
