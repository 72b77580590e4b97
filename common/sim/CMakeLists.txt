# Simulated world: plain C++ (Eigen, yaml-cpp for scenarios); no middleware, no images.
add_library(cdemo_sim STATIC
  src/scenario.cpp
  src/sim_config.cpp
  src/simulator.cpp
  src/ground_truth.cpp
  src/policy.cpp
  src/rollout.cpp
  src/pose_estimator.cpp)
target_include_directories(cdemo_sim PUBLIC include)
target_link_libraries(cdemo_sim PUBLIC Eigen3::Eigen cdemo_geometry cdemo_core PRIVATE cdemo_formats yaml-cpp cdemo_warnings)
set_target_properties(cdemo_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
