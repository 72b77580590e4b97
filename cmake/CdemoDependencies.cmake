# Every dependency is a Debian 12 package; deploy/install-deps.sh installs them.
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Curses REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(PNG REQUIRED)
# Boost.Math (header only): exact Student t and normal quantiles for the experiment's
# intervals and the oracle teacher's paired tests.
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Debian ships OpenCVConfig.cmake only in the libopencv-dev metapackage, which pulls
# in every OpenCV module; we need three, so import them directly.
find_path(CDEMO_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(CDEMO_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  add_library(opencv::${module} SHARED IMPORTED)
  set_target_properties(opencv::${module} PROPERTIES
    IMPORTED_LOCATION ${CDEMO_OPENCV_${module}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${CDEMO_OPENCV_INCLUDE_DIR})
endforeach()
set_property(TARGET opencv::imgproc APPEND PROPERTY INTERFACE_LINK_LIBRARIES opencv::core)
set_property(TARGET opencv::imgcodecs APPEND PROPERTY INTERFACE_LINK_LIBRARIES opencv::imgproc)

find_program(CDEMO_FASTDDSGEN fastddsgen REQUIRED)
