# Pictures: Fig. 7-like trajectory PNGs.
add_library(cdemo_plot STATIC src/trajectory_plot.cpp)
target_include_directories(cdemo_plot PUBLIC include)
target_link_libraries(cdemo_plot PUBLIC cdemo_core cdemo_sim PRIVATE opencv::imgproc PNG::PNG cdemo_util cdemo_warnings)
