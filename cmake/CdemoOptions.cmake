option(CDEMO_BUILD_TESTS "Build the test suite" ON)
option(CDEMO_BUILD_BENCH "Build the benchmarks" ON)
option(CDEMO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CDEMO_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(CDEMO_TSAN "Build with ThreadSanitizer (the tsan preset)" OFF)

# Warnings are errors for our own code only; generated IDL code gets its own flags.
add_library(cdemo_warnings INTERFACE)
target_compile_options(cdemo_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports -Wrestrict inside libstdc++'s std::string at -O3 (GCC bug 105329).
  target_compile_options(cdemo_warnings INTERFACE -Wno-restrict)
endif()

if(CDEMO_SANITIZE AND CDEMO_TSAN)
  message(FATAL_ERROR "CDEMO_SANITIZE (ASan) and CDEMO_TSAN cannot be combined")
endif()
if(CDEMO_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(CDEMO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
