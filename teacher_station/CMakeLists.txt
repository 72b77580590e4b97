# Teacher station: model and policies (plain C++), DDS adapter, and the app
# (ncurses UI or headless --auto POLICY).
add_subdirectory(model)
add_subdirectory(link)
add_subdirectory(oracle)

add_executable(teacher_station
  src/main.cpp
  src/event_apply.cpp
  src/headless.cpp
  src/oracle_factory.cpp
  src/curses_ui.cpp)
target_include_directories(teacher_station PRIVATE src ${CURSES_INCLUDE_DIRS})
target_link_libraries(teacher_station PRIVATE cdemo_station_link cdemo_station_model cdemo_oracle cdemo_formats
  cdemo_util CLI11::CLI11 spdlog::spdlog ${CURSES_LIBRARIES} cdemo_warnings)
