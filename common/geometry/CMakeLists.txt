# Plane geometry shared by the robot-side code and the simulator: Vec2, Pose2, angles,
# frame changes and the SPL field's dimensions. Header only, on Eigen; nothing else.
add_library(cdemo_geometry INTERFACE)
target_include_directories(cdemo_geometry INTERFACE include)
target_link_libraries(cdemo_geometry INTERFACE Eigen3::Eigen)
