# Thin DDS adapters: participant ownership, typed readers/writers, conversions.
add_library(cdemo_dds STATIC src/participant.cpp src/convert.cpp)
target_include_directories(cdemo_dds PUBLIC include)
target_link_libraries(cdemo_dds PUBLIC cdemo_msgs cdemo_core fastrtps PRIVATE spdlog::spdlog cdemo_warnings)
target_compile_definitions(cdemo_dds PRIVATE
  CDEMO_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/cdemo_qos.xml")
