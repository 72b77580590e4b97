# Behaviour: the decision interface, perception (free space and ball) and the dribbling
# FSM. Robot-side plain C++: no simulator, no renderer, no middleware.
add_library(cdemo_behavior STATIC src/ball_search.cpp src/dribbling_fsm.cpp
  src/perception.cpp src/stuck_monitor.cpp)
target_include_directories(cdemo_behavior PUBLIC include)
target_link_libraries(cdemo_behavior PUBLIC cdemo_core cdemo_geometry cdemo_hardware cdemo_vision
  PRIVATE cdemo_warnings)
