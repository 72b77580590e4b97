# Behaviour: the decision interface, perception and the dribbling FSM. Plain C++,
# no middleware.
add_library(cdemo_behavior STATIC src/dribbling_fsm.cpp src/perception.cpp)
target_include_directories(cdemo_behavior PUBLIC include)
target_link_libraries(cdemo_behavior PUBLIC cdemo_core cdemo_hardware cdemo_vision cdemo_sim
  PRIVATE cdemo_warnings)
