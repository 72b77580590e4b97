# cdemo_experiment: launches the store, teacher and robots as processes for the
# paper's experiment and prints its tables.
set(CDEMO_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/generated/cdemo/experiment/build_info.hpp)
add_custom_target(cdemo_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CDEMO_BUILD_INFO}
    -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${CDEMO_BUILD_INFO}
  COMMENT "build_info.hpp (commit)")
add_library(cdemo_experiment_lib STATIC src/experiment.cpp src/tables.cpp src/from_session.cpp)
add_dependencies(cdemo_experiment_lib cdemo_build_info)
target_include_directories(cdemo_experiment_lib PUBLIC include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(cdemo_experiment_lib
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE cdemo_store_client cdemo_dds cdemo_formats cdemo_session cdemo_sim cdemo_util cdemo_core fmt::fmt
  cdemo_warnings)

if(CDEMO_HAVE_ETCD)
  # --store-backend etcd: the cluster it starts, and clearing a named one's prefix.
  target_link_libraries(cdemo_experiment_lib PRIVATE cdemo_store_etcd)
endif()

add_executable(cdemo_experiment src/main.cpp)
target_link_libraries(cdemo_experiment PRIVATE cdemo_experiment_lib cdemo_util CLI11::CLI11
  cdemo_warnings)
# The launcher starts these; build them with it.
add_dependencies(cdemo_experiment robot_agent corrections_store teacher_station)

# cdemo_policy_bounds: what teaching could achieve on a layout at best (docs/results.md).
add_library(cdemo_policy_bounds_lib STATIC src/policy_bounds.cpp)
target_include_directories(cdemo_policy_bounds_lib PUBLIC include)
target_link_libraries(cdemo_policy_bounds_lib PUBLIC cdemo_sim cdemo_core
  PRIVATE cdemo_util fmt::fmt cdemo_warnings)
add_executable(cdemo_policy_bounds src/policy_bounds_main.cpp)
target_link_libraries(cdemo_policy_bounds PRIVATE cdemo_policy_bounds_lib cdemo_formats cdemo_util
  spdlog::spdlog CLI11::CLI11 cdemo_warnings)
