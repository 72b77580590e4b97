# The simulated Nao camera (renderer). Depends on the simulator's world state, so it is a
# library of its own that robot-side code does not link.
add_library(cdemo_renderer STATIC src/renderer.cpp)
target_include_directories(cdemo_renderer PUBLIC include)
target_link_libraries(cdemo_renderer PUBLIC cdemo_vision cdemo_sim opencv::core
  PRIVATE cdemo_warnings)
set_target_properties(cdemo_renderer PROPERTIES POSITION_INDEPENDENT_CODE ON)
