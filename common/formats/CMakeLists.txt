# File formats: JSON states and corrections, YAML configuration.
add_library(cdemo_formats STATIC src/json_formats.cpp src/config_files.cpp)
target_include_directories(cdemo_formats PUBLIC include)
target_link_libraries(cdemo_formats PUBLIC cdemo_core nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp cdemo_warnings)
