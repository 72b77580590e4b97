# Trials of one scenario in the simulator: the robot's FSM, perception and decision maker
# against a fresh simulated world per trial. Shared by robot_agent and cdemo_sweep.
add_library(cdemo_trial_runner STATIC src/trial_runner.cpp)
target_include_directories(cdemo_trial_runner PUBLIC include)
target_link_libraries(cdemo_trial_runner
  PUBLIC cdemo_behavior cdemo_sim cdemo_vision
  PRIVATE cdemo_sim_backend cdemo_renderer cdemo_util cdemo_warnings)
