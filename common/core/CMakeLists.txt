# Decision core: the paper's algorithms, plain C++ with no I/O and no middleware.
add_library(cdemo_core STATIC
  src/types.cpp
  src/decision_config.cpp
  src/free_space.cpp
  src/selectors.cpp
  src/similarity.cpp
  src/correction_index.cpp
  src/l1_scan.cpp
  src/reuse.cpp
  src/outcome.cpp
  src/approvals.cpp)
target_include_directories(cdemo_core PUBLIC include)
target_link_libraries(cdemo_core PRIVATE cdemo_warnings)
set_target_properties(cdemo_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
