# Behaviour: the decision interface and the dribbling FSM. Plain C++, no middleware.
add_library(cdemo_behavior INTERFACE)
target_include_directories(cdemo_behavior INTERFACE include)
target_link_libraries(cdemo_behavior INTERFACE cdemo_core)
