# Simulated world: plain C++ (Eigen, yaml-cpp for scenarios, OpenCV for pictures).
add_library(cdemo_sim INTERFACE)
target_include_directories(cdemo_sim INTERFACE include)
target_link_libraries(cdemo_sim INTERFACE Eigen3::Eigen)
