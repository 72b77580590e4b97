# Hardware interfaces of the robot (header only). Robot-side: geometry and OpenCV core,
# never the simulator.
add_library(cdemo_hardware INTERFACE)
target_include_directories(cdemo_hardware INTERFACE include)
target_link_libraries(cdemo_hardware INTERFACE opencv::core cdemo_geometry)
