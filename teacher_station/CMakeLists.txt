# Teacher station: model and policies (plain C++), DDS adapter, and the app
# (ncurses UI or headless --auto POLICY).
add_subdirectory(model)
add_subdirectory(link)
add_subdirectory(oracle)

# The headless loop, a library of its own so that a test can run it in-process.
add_library(cdemo_station_headless STATIC src/headless.cpp)
target_include_directories(cdemo_station_headless PUBLIC src)
target_link_libraries(cdemo_station_headless PUBLIC cdemo_station_link cdemo_station_model
  cdemo_util PRIVATE spdlog::spdlog cdemo_warnings)

add_executable(teacher_station
  src/main.cpp
  src/event_apply.cpp
  src/oracle_factory.cpp
  src/curses_ui.cpp)
target_include_directories(teacher_station PRIVATE src ${CURSES_INCLUDE_DIRS})
target_link_libraries(teacher_station PRIVATE cdemo_station_headless cdemo_station_link
  cdemo_station_model cdemo_oracle cdemo_robot_model cdemo_formats cdemo_session cdemo_util CLI11::CLI11 spdlog::spdlog
  ${CURSES_LIBRARIES} cdemo_warnings)
