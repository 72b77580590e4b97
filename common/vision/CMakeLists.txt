# Nao camera model, the simulated camera (renderer) and visual-sonar free-space detection.
# Plain C++: Eigen and OpenCV core/imgproc, no middleware.
add_library(cdemo_vision STATIC
  src/camera.cpp
  src/renderer.cpp
  src/free_space_detector.cpp
  src/perception.cpp)
target_include_directories(cdemo_vision PUBLIC include)
target_link_libraries(cdemo_vision
  PUBLIC cdemo_core cdemo_sim Eigen3::Eigen opencv::core opencv::imgproc
  PRIVATE cdemo_warnings)
set_target_properties(cdemo_vision PROPERTIES POSITION_INDEPENDENT_CODE ON)
