# A launcher that starts one child with util::ChildProcess and then waits to be killed.
add_executable(child_process_launcher child_process_launcher.cpp)
target_link_libraries(child_process_launcher PRIVATE cdemo_util cdemo_warnings)
cdemo_add_test(NAME child_process_test SOURCES child_process_test.cpp LIBS cdemo_util
  LABELS util multiprocess TIMEOUT 60)
add_dependencies(child_process_test child_process_launcher)
cdemo_add_test(NAME test_domains_test SOURCES test_domains_test.cpp LABELS util multiprocess
  TIMEOUT 60)
