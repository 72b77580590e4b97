# Benchmarks: speed targets are checked here, never in timed unit tests.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE cdemo_core benchmark::benchmark cdemo_warnings)
