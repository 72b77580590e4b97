# The robot's hardware over the simulated world, cameras (renderer) and motion.
add_library(cdemo_sim_backend STATIC src/simulated_robot.cpp)
target_include_directories(cdemo_sim_backend PUBLIC include)
target_link_libraries(cdemo_sim_backend PUBLIC cdemo_hardware cdemo_sim cdemo_vision
  cdemo_renderer PRIVATE cdemo_warnings)
