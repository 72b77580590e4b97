# The corrections store: a versioned SQLite database (engine), its DDS face
# (service) and the corrections_store program with its people's subcommands (app).
add_library(cdemo_store_engine STATIC engine/src/store.cpp engine/src/change_logic.cpp
  engine/src/conflict_index.cpp)
target_include_directories(cdemo_store_engine PUBLIC engine/include)
target_link_libraries(cdemo_store_engine PUBLIC cdemo_core PRIVATE SQLite::SQLite3 cdemo_warnings)

add_library(cdemo_store_service STATIC service/src/service.cpp service/src/admission.cpp)
target_include_directories(cdemo_store_service PUBLIC service/include)
target_link_libraries(cdemo_store_service PUBLIC cdemo_store_engine cdemo_dds
  PRIVATE spdlog::spdlog cdemo_warnings)

add_executable(corrections_store app/main.cpp app/status.cpp app/backend.cpp)
target_link_libraries(corrections_store PRIVATE cdemo_store_service cdemo_store_client
  cdemo_formats cdemo_util CLI11::CLI11 spdlog::spdlog cdemo_warnings)

add_subdirectory(fuzz)

# The etcd storage engine (cmake/CdemoEtcd.cmake): built only when gRPC and etcd's
# protos are installed; corrections_store then takes --backend etcd.
if(CDEMO_HAVE_ETCD)
  add_library(cdemo_store_etcd STATIC engine/src/etcd_client.cpp engine/src/etcd_store.cpp
    engine/src/etcd_codec.cpp engine/src/etcd_local_cluster.cpp)
  target_include_directories(cdemo_store_etcd PUBLIC engine/include)
  target_link_libraries(cdemo_store_etcd PUBLIC cdemo_store_engine cdemo_util PRIVATE cdemo_etcd_proto
    cdemo_warnings)
  target_compile_definitions(cdemo_store_etcd PUBLIC CDEMO_HAVE_ETCD=1)
  target_link_libraries(corrections_store PRIVATE cdemo_store_etcd)
endif()
