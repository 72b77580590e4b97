# The teacher station's DDS adapter: samples in as validated views, answers out.
add_library(cdemo_station_link STATIC src/station_link.cpp src/views_from_msg.cpp
  src/ping_echo.cpp)
target_include_directories(cdemo_station_link PUBLIC include)
target_link_libraries(cdemo_station_link PUBLIC cdemo_station_model cdemo_dds cdemo_store_client
  cdemo_session
  cdemo_util PRIVATE spdlog::spdlog cdemo_warnings)
