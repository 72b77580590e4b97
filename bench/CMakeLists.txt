# Benchmarks: speed targets are checked here, never in timed unit tests.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE cdemo_core cdemo_util benchmark::benchmark cdemo_warnings)
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE cdemo_vision cdemo_renderer cdemo_util benchmark::benchmark
  cdemo_warnings)
# Corrections store: durable commits/s and propagation to 10 robot processes.
add_executable(store_bench_robot store_bench_robot.cpp)
target_link_libraries(store_bench_robot PRIVATE cdemo_store_client cdemo_util CLI11::CLI11 cdemo_warnings)
add_executable(store_bench store_bench.cpp)
target_link_libraries(store_bench PRIVATE cdemo_store_client cdemo_util SQLite::SQLite3 benchmark::benchmark
  cdemo_warnings)
target_compile_definitions(store_bench PRIVATE
  CDEMO_STORE_BINARY="$<TARGET_FILE:corrections_store>"
  CDEMO_STORE_BENCH_ROBOT="$<TARGET_FILE:store_bench_robot>")
add_dependencies(store_bench corrections_store store_bench_robot)
# The soak of issue 13 (a million additions through a running store); not a ctest.
add_executable(store_soak store_soak.cpp)
target_link_libraries(store_soak PRIVATE cdemo_store_client cdemo_util SQLite::SQLite3 CLI11::CLI11
  cdemo_warnings)
target_compile_definitions(store_soak PRIVATE CDEMO_STORE_BINARY="$<TARGET_FILE:corrections_store>")
add_dependencies(store_soak corrections_store)
# Simulator: ground-truth free space and the oracle's rollouts.
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE cdemo_sim benchmark::benchmark cdemo_warnings)
target_compile_definitions(sim_bench PRIVATE CDEMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Teacher round trip per answer path (DDS thread, headless loop, curses), beside a raw
# DDS round trip to the same station process; --domain and a profile for other hosts.
add_executable(teacher_roundtrip_bench teacher_roundtrip_bench.cpp)
target_link_libraries(teacher_roundtrip_bench PRIVATE cdemo_teacher_link CLI11::CLI11
  spdlog::spdlog cdemo_util util cdemo_warnings)
target_compile_definitions(teacher_roundtrip_bench PRIVATE
  CDEMO_TEACHER_STATION="$<TARGET_FILE:teacher_station>")
add_dependencies(teacher_roundtrip_bench teacher_station)
# Corrections store without DDS: commit cost next to the disk's floors; the conflict scan.
add_executable(store_engine_bench store_engine_bench.cpp)
target_link_libraries(store_engine_bench PRIVATE cdemo_store_engine cdemo_util SQLite::SQLite3
  benchmark::benchmark cdemo_warnings)
# The etcd engine beside raw etcd Txns of the same keys (issue 23); starts its own
# cluster with the tests' launcher (tests/corrections_store/etcd_fixture.hpp).
if(CDEMO_HAVE_ETCD AND CDEMO_BUILD_TESTS)
  add_executable(store_etcd_bench store_etcd_bench.cpp)
  target_include_directories(store_etcd_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(store_etcd_bench PRIVATE cdemo_store_etcd cdemo_test_support CLI11::CLI11
    cdemo_warnings)
  target_compile_definitions(store_etcd_bench PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
endif()
# The store through a corrections_store --backend etcd gateway on a 3-member cluster it
# starts, beside raw etcd Txns and raw DDS fan-out in the same run; --fill 1000000 for
# the size, opening, stats and catch-up figures (issue 23).
if(CDEMO_HAVE_ETCD)
  add_executable(store_etcd_gateway_bench store_etcd_gateway_bench.cpp)
  target_link_libraries(store_etcd_gateway_bench PRIVATE cdemo_store_etcd cdemo_store_client
    cdemo_util CLI11::CLI11 cdemo_warnings)
  target_compile_definitions(store_etcd_gateway_bench PRIVATE
    CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}"
    CDEMO_STORE_BINARY="$<TARGET_FILE:corrections_store>"
    CDEMO_STORE_BENCH_ROBOT="$<TARGET_FILE:store_bench_robot>")
  add_dependencies(store_etcd_gateway_bench corrections_store store_bench_robot)
endif()
# Two gateways on one etcd cluster: how soon B publishes what A committed, by the
# watch and by the old poll, beside a raw etcd watch (issue 23).
if(CDEMO_HAVE_ETCD)
  add_executable(store_follow_bench store_follow_bench.cpp)
  target_link_libraries(store_follow_bench PRIVATE cdemo_store_etcd cdemo_store_service
    cdemo_store_client CLI11::CLI11 cdemo_warnings)
  target_compile_definitions(store_follow_bench PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
endif()
