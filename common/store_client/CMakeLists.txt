# Client side of the corrections store: submissions, the live set, store status (DDS adapter).
add_library(cdemo_store_client STATIC src/store_client.cpp src/outbox.cpp)
target_include_directories(cdemo_store_client PUBLIC include)
target_link_libraries(cdemo_store_client PUBLIC cdemo_dds cdemo_core cdemo_formats
  PRIVATE spdlog::spdlog cdemo_warnings)
