# Benchmarks: speed targets are checked here, never in timed unit tests.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE cdemo_core benchmark::benchmark cdemo_warnings)
# Simulator: ground-truth free space and the oracle's rollouts.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE cdemo_sim benchmark::benchmark cdemo_warnings)
target_compile_definitions(sim_bench PRIVATE CDEMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
