cmake_minimum_required(VERSION 3.22)
project(corrective_demo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(CdemoOptions)
include(CdemoDependencies)
include(CdemoEtcd)

enable_testing()

# Dependencies point one way: common, then the apps, then tests and benches.
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(robot_agent)
add_subdirectory(corrections_store)
add_subdirectory(teacher_station)
add_subdirectory(deploy/experiment)
if(CDEMO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(CDEMO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# install() rules, and the Debian packages of each role (deploy/package.sh).
include(CdemoInstall)
