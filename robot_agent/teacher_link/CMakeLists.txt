# The robot side of the teacher protocol: a DDS adapter around the decision core.
add_library(cdemo_teacher_link STATIC
  src/teacher_link_config.cpp
  src/teacher_decision_maker.cpp
  src/robot_status_publisher.cpp)
# The behaviour's DecisionMaker interface comes through cdemo_behavior, a link the
# robot-side closure check sees (issue 26: a raw include path of its headers hid it).
target_include_directories(cdemo_teacher_link PUBLIC include)
target_link_libraries(cdemo_teacher_link PUBLIC cdemo_behavior cdemo_core cdemo_geometry cdemo_dds
  spdlog::spdlog PRIVATE cdemo_warnings)
