# cdemo_sweep: the robustness sweep of the hand-coded robot (docs/simulation.md).
add_library(cdemo_sweep_lib STATIC src/layouts.cpp src/sweep.cpp)
target_include_directories(cdemo_sweep_lib PUBLIC include)
target_link_libraries(cdemo_sweep_lib PUBLIC cdemo_sim
  PRIVATE cdemo_trial_runner cdemo_behavior cdemo_core fmt::fmt cdemo_warnings)

add_executable(cdemo_sweep src/main.cpp)
target_link_libraries(cdemo_sweep PRIVATE cdemo_sweep_lib cdemo_util spdlog::spdlog CLI11::CLI11
  cdemo_warnings)
