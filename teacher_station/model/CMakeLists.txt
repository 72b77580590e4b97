# The teacher station's model, screen layout and scripted teachers (the oracle on
# the simulator's rollouts): plain C++, no DDS and no terminal, so that all of it is tested without either.
add_library(cdemo_station_model STATIC src/station_model.cpp src/policy.cpp src/screen.cpp
  src/oracle_policy.cpp)
target_include_directories(cdemo_station_model PUBLIC include)
target_link_libraries(cdemo_station_model PUBLIC cdemo_core cdemo_sim PRIVATE cdemo_util cdemo_warnings)
