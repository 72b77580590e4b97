# Robot-side vision: the Nao camera model, visual-sonar free-space detection, the ball
# detector and its filter, and the world-model pieces (pose noise, goal flags). Plain C++
# on Eigen and OpenCV core; no simulator, no renderer, no middleware, so that a Nao
# backend can link it.
add_library(cdemo_vision STATIC
  src/camera.cpp
  src/free_space_detector.cpp
  src/perception.cpp
  src/ball_detector.cpp
  src/ball_filter.cpp)
target_include_directories(cdemo_vision PUBLIC include)
target_link_libraries(cdemo_vision
  PUBLIC cdemo_core cdemo_geometry Eigen3::Eigen opencv::core
  PRIVATE cdemo_warnings)
set_target_properties(cdemo_vision PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The simulated camera: draws a sim::WorldState. Used by the sim backend, tests and
# benchmarks only; robot-side code never links it.
add_subdirectory(renderer)
