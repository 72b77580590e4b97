# File formats: JSON states and corrections, YAML configuration; bounded input readers.
add_library(cdemo_formats STATIC src/input.cpp src/yaml_input.cpp src/json_formats.cpp
  src/config_files.cpp)
target_include_directories(cdemo_formats PUBLIC include)
target_link_libraries(cdemo_formats PUBLIC cdemo_core nlohmann_json::nlohmann_json yaml-cpp
  PRIVATE cdemo_util cdemo_warnings)
set_target_properties(cdemo_formats PROPERTIES POSITION_INDEPENDENT_CODE ON)
