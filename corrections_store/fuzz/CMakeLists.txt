# The fuzz entry points, built into every configuration: the gcc test replays a
# corpus through them, and the `fuzz` preset links them with libFuzzer.
add_library(cdemo_store_fuzz_targets STATIC fuzz_targets.cpp)
target_include_directories(cdemo_store_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdemo_store_fuzz_targets PUBLIC cdemo_store_service cdemo_formats
  PRIVATE cdemo_warnings)
# Every other reader of hostile input: the files (JSON, YAML; no store needed), then the
# DDS samples of every program and the CLI's import.
add_library(cdemo_file_fuzz_targets STATIC file_fuzz_targets.cpp)
target_include_directories(cdemo_file_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdemo_file_fuzz_targets PUBLIC cdemo_formats cdemo_replay cdemo_sim
  PRIVATE cdemo_warnings)
add_library(cdemo_input_fuzz_targets STATIC input_fuzz_targets.cpp)
target_include_directories(cdemo_input_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdemo_input_fuzz_targets PUBLIC cdemo_file_fuzz_targets
  cdemo_store_service cdemo_formats cdemo_station_link PRIVATE cdemo_warnings)

if(CDEMO_BUILD_FUZZERS)
  # libFuzzer steers by the coverage of the code under test, so the store, the
  # formats and the generated types must be instrumented too, not just the driver:
  # the preset puts -fsanitize=fuzzer-no-link,address,undefined into CMAKE_<LANG>_FLAGS
  # for every target, and only the two drivers link libFuzzer's main.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CDEMO_BUILD_FUZZERS needs clang (use `cmake --preset fuzz`)")
  endif()
  if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
    message(FATAL_ERROR "CDEMO_BUILD_FUZZERS needs -fsanitize=fuzzer-no-link in "
      "CMAKE_CXX_FLAGS, or libFuzzer sees no coverage of the store (use `cmake --preset fuzz`)")
  endif()
  foreach(target submit import json yaml dds cli_import)
    add_executable(store_fuzz_${target} fuzz_${target}_main.cpp)
    if(target STREQUAL "json" OR target STREQUAL "yaml")
      target_link_libraries(store_fuzz_${target} PRIVATE cdemo_file_fuzz_targets cdemo_warnings)
    else()
      target_link_libraries(store_fuzz_${target} PRIVATE cdemo_store_fuzz_targets
        cdemo_input_fuzz_targets cdemo_warnings)
    endif()
    target_link_options(store_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
  # Regenerates the valid seeds after a change of the IDL or the file format; not
  # part of the preset's build, see docs/store.md.
  add_executable(store_fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(store_fuzz_make_seeds PRIVATE cdemo_store_fuzz_targets cdemo_warnings)
  target_link_options(store_fuzz_make_seeds PRIVATE -fsanitize=address,undefined)

  # A short bounded run of each fuzzer (label `fuzz`); run_fuzzer.sh starts from a
  # fresh copy of the seed corpus in the build tree and fails on any finding.
  set(CDEMO_FUZZ_SECONDS 25 CACHE STRING "Seconds of the store fuzzers' runs under ctest")
  # Shorter for the four input fuzzers, so that the whole CI fuzz step (two at a time)
  # stays near a minute.
  set(CDEMO_FUZZ_INPUT_SECONDS 15 CACHE STRING "Seconds of the input fuzzers' runs under ctest")
  set(seed_corpus ${PROJECT_SOURCE_DIR}/tests/corrections_store/fuzz_corpus)
  foreach(target submit import json yaml dds cli_import)
    if(target STREQUAL "submit" OR target STREQUAL "import")
      set(seconds ${CDEMO_FUZZ_SECONDS})
    else()
      set(seconds ${CDEMO_FUZZ_INPUT_SECONDS})
    endif()
    add_test(NAME store_fuzz_${target}_run
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh
        $<TARGET_FILE:store_fuzz_${target}> ${seed_corpus}/${target}
        ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work/${target} ${seconds})
    math(EXPR limit "${seconds} + 120")
    set_tests_properties(store_fuzz_${target}_run PROPERTIES LABELS fuzz TIMEOUT ${limit})
  endforeach()
endif()
