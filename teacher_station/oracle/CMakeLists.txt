# The oracle teacher: a scripted expert that judges the robots' choices by simulating
# them on the ground truth (docs/algorithms.md, "The oracle teacher"). Apart from the
# station's model so that only the programs that want it link the simulator.
add_library(cdemo_oracle STATIC src/oracle_policy.cpp)
target_include_directories(cdemo_oracle PUBLIC include)
target_link_libraries(cdemo_oracle PUBLIC cdemo_station_model cdemo_core cdemo_sim
  PRIVATE cdemo_util cdemo_warnings)
