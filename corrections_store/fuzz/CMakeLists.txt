# The fuzz entry points, built into every configuration: the gcc test replays a
# corpus through them, and the `fuzz` preset links them with libFuzzer.
add_library(cdemo_store_fuzz_targets STATIC fuzz_targets.cpp)
target_include_directories(cdemo_store_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdemo_store_fuzz_targets PUBLIC cdemo_store_service cdemo_formats
  PRIVATE cdemo_warnings)

if(CDEMO_BUILD_FUZZERS)
  foreach(target submit import)
    add_executable(store_fuzz_${target} fuzz_${target}_main.cpp)
    target_link_libraries(store_fuzz_${target} PRIVATE cdemo_store_fuzz_targets cdemo_warnings)
    target_compile_options(store_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(store_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
