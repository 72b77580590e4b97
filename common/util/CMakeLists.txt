# Process plumbing shared by every program: logs, signals, progress.
add_library(cdemo_util STATIC src/logging.cpp src/signals.cpp src/progress.cpp
  src/child_process.cpp src/program.cpp src/statistics.cpp src/exit_deadline.cpp src/wait.cpp
  src/output_file.cpp src/settings_file.cpp)
target_include_directories(cdemo_util PUBLIC include)
target_link_libraries(cdemo_util PUBLIC cdemo_core spdlog::spdlog fmt::fmt
  PRIVATE Boost::headers cdemo_warnings)
# cdemo_formats (PIC) writes its outputs through output_file.cpp.
set_target_properties(cdemo_util PROPERTIES POSITION_INDEPENDENT_CODE ON)
