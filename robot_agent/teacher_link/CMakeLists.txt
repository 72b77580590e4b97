# The robot side of the teacher protocol: a DDS adapter around the decision core.
add_library(cdemo_teacher_link STATIC
  src/teacher_link_config.cpp
  src/teacher_decision_maker.cpp
  src/robot_status_publisher.cpp)
target_include_directories(cdemo_teacher_link PUBLIC include
  ${CMAKE_CURRENT_SOURCE_DIR}/../behavior/include)
target_link_libraries(cdemo_teacher_link PUBLIC cdemo_core cdemo_geometry cdemo_dds spdlog::spdlog
  PRIVATE cdemo_warnings)
