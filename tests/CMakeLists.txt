include(GoogleTest)

# Shared helpers for tests: temporary folders, child processes, DDS domain ids.
add_library(cdemo_test_support STATIC support/test_support.cpp)
target_include_directories(cdemo_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdemo_test_support PUBLIC cdemo_core cdemo_util GTest::gtest PRIVATE cdemo_warnings)
target_compile_definitions(cdemo_test_support PUBLIC
  CDEMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CDEMO_BINARY_DIR="${PROJECT_BINARY_DIR}")

# cdemo_add_test(NAME name SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
# SERIAL: nothing else runs beside it (a test that measures service under load, whose
# margin the other tests' CPU use would eat on 2 cores).
function(cdemo_add_test)
  cmake_parse_arguments(T "SERIAL" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} cdemo_test_support GTest::gtest_main GTest::gmock
    cdemo_warnings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  # One label, the names joined by "+" ("store+multiprocess"): gtest_discover_tests
  # keeps only the first item of a list property (the tsan preset's label filter then
  # matched nothing), and ctest -L is a regex search, so -L multiprocess still finds it.
  string(REPLACE ";" "+" labels "${T_LABELS}")
  gtest_discover_tests(${T_NAME}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${labels}" RUN_SERIAL ${serial})
endfunction()

add_subdirectory(core)
add_subdirectory(formats)
add_subdirectory(dds)
foreach(dir util sim vision robot_agent corrections_store teacher_station integration deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
