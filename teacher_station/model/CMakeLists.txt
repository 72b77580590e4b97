# The teacher station's model, screen layout and simple scripted teachers: plain C++,
# no DDS, no terminal and no simulator (the oracle is in ../oracle), tested without any.
add_library(cdemo_station_model STATIC src/station_model.cpp src/policy.cpp src/screen.cpp
  src/field_view.cpp src/truth_buffer.cpp)
target_include_directories(cdemo_station_model PUBLIC include)
target_link_libraries(cdemo_station_model PUBLIC cdemo_core PRIVATE cdemo_geometry cdemo_warnings)
