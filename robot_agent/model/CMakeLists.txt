# The robot as a model: its FSM and selectors over the simulator with a perception error
# model in place of the cameras (the oracle teacher's rollouts), and the measurement of
# that model from the real renderer and detectors (cdemo_perception_model).
add_library(cdemo_robot_model STATIC src/perception_model.cpp src/measured_defaults.cpp
  src/robot_rollout.cpp)
target_include_directories(cdemo_robot_model PUBLIC include)
target_link_libraries(cdemo_robot_model PUBLIC cdemo_behavior cdemo_sim cdemo_vision
  cdemo_sim_backend
  PRIVATE cdemo_warnings)

add_library(cdemo_perception_measure STATIC src/measure.cpp src/validate.cpp)
target_include_directories(cdemo_perception_measure PUBLIC include)
target_link_libraries(cdemo_perception_measure PUBLIC cdemo_robot_model
  PRIVATE cdemo_renderer cdemo_trial_runner cdemo_util cdemo_warnings)

add_executable(cdemo_perception_model src/main.cpp)
target_link_libraries(cdemo_perception_model PRIVATE cdemo_perception_measure cdemo_formats
  cdemo_util CLI11::CLI11 spdlog::spdlog cdemo_warnings)
