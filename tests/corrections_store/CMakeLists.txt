# Corrections store: real store processes over DDS on loopback, real SQLite files.
add_executable(store_test_client store_test_client.cpp)
target_link_libraries(store_test_client PRIVATE cdemo_store_client cdemo_util CLI11::CLI11 cdemo_warnings)

cdemo_add_test(NAME store_engine_test SOURCES store_engine_test.cpp
  LIBS cdemo_store_engine cdemo_store_client cdemo_formats SQLite::SQLite3 LABELS store TIMEOUT 60)
cdemo_add_test(NAME conflict_index_test SOURCES conflict_index_test.cpp
  LIBS cdemo_store_engine LABELS store TIMEOUT 120)
cdemo_add_test(NAME store_dds_test SOURCES store_dds_test.cpp
  LIBS cdemo_store_client cdemo_store_engine cdemo_formats LABELS store multiprocess TIMEOUT 120)
cdemo_add_test(NAME live_set_gap_test SOURCES live_set_gap_test.cpp
  LIBS cdemo_store_client LABELS store threaded TIMEOUT 60)
cdemo_add_test(NAME store_cli_test SOURCES store_cli_test.cpp
  LIBS cdemo_store_client cdemo_store_engine cdemo_formats SQLite::SQLite3 LABELS store multiprocess TIMEOUT 120)
cdemo_add_test(NAME store_storage_test SOURCES store_storage_test.cpp
  LIBS cdemo_store_client cdemo_store_engine cdemo_formats SQLite::SQLite3 LABELS store multiprocess TIMEOUT 180)
cdemo_add_test(NAME store_crash_test SOURCES store_crash_test.cpp
  LIBS cdemo_store_engine cdemo_store_client LABELS store multiprocess TIMEOUT 180)
cdemo_add_test(NAME store_fuzz_replay_test SOURCES store_fuzz_replay_test.cpp
  LIBS cdemo_store_fuzz_targets LABELS store TIMEOUT 120)
target_compile_definitions(store_fuzz_replay_test PRIVATE
  STORE_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus")
# Approvals as their own kind (issue 25): engine, store over DDS with a robot's decider, CLI.
cdemo_add_test(NAME store_approvals_test SOURCES store_approvals_test.cpp
  LIBS cdemo_store_client cdemo_store_engine cdemo_formats cdemo_behavior SQLite::SQLite3
  LABELS store multiprocess TIMEOUT 120)
# The programs the tests start.
foreach(t store_dds_test store_cli_test store_storage_test store_crash_test store_approvals_test)
  add_dependencies(${t} corrections_store store_test_client)
endforeach()

# The flood test's hostile peer, and the test (issue 13).
add_executable(store_flooder store_flooder.cpp)
target_link_libraries(store_flooder PRIVATE cdemo_dds cdemo_core CLI11::CLI11 cdemo_warnings)
cdemo_add_test(NAME store_flood_test SOURCES store_flood_test.cpp
  LIBS cdemo_store_client cdemo_store_engine LABELS store multiprocess TIMEOUT 240 SERIAL)
add_dependencies(store_flood_test corrections_store store_flooder)
cdemo_add_test(NAME store_admission_test SOURCES admission_test.cpp
  LIBS cdemo_store_service LABELS store TIMEOUT 30)
# The input fuzzers' corpora (seeds and findings) through their entry points.
cdemo_add_test(NAME input_fuzz_replay_test SOURCES input_fuzz_replay_test.cpp
  LIBS cdemo_input_fuzz_targets LABELS store TIMEOUT 120)
target_compile_definitions(input_fuzz_replay_test PRIVATE
  INPUT_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus")
# A storage error during a catch-up, injected through an SQLite VFS (issue 26).
cdemo_add_test(NAME catch_up_storage_error_test SOURCES catch_up_storage_error_test.cpp
  LIBS cdemo_store_service cdemo_store_client cdemo_store_engine SQLite::SQLite3 LABELS store
  TIMEOUT 60)

# The storage engines (issue 23): the conformance suite on SQLite and on a real etcd,
# and the etcd engine's failure tests (leader loss, NOSPACE, compaction). Without the
# etcd engine the etcd halves skip with the reason.
set(_etcd_libs "")
if(CDEMO_HAVE_ETCD)
  set(_etcd_libs cdemo_store_etcd)
endif()
cdemo_add_test(NAME store_conformance_test SOURCES store_conformance_test.cpp
  LIBS cdemo_store_engine ${_etcd_libs} cdemo_store_client LABELS store etcd TIMEOUT 180)
target_compile_definitions(store_conformance_test PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
if(CDEMO_HAVE_ETCD)
  cdemo_add_test(NAME store_etcd_failure_test SOURCES store_etcd_failure_test.cpp
    LIBS cdemo_store_etcd cdemo_store_client LABELS store etcd multiprocess TIMEOUT 240)
  target_compile_definitions(store_etcd_failure_test PRIVATE
    CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
endif()
# The etcd engine's log read in bounded windows (a log of several windows, whole).
if(CDEMO_HAVE_ETCD)
  cdemo_add_test(NAME store_etcd_log_test SOURCES store_etcd_log_test.cpp
    LIBS cdemo_store_etcd cdemo_store_client LABELS store etcd TIMEOUT 120)
  target_compile_definitions(store_etcd_log_test PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
endif()
if(CDEMO_HAVE_ETCD)
  cdemo_add_test(NAME store_etcd_cli_test SOURCES store_etcd_cli_test.cpp
    LIBS cdemo_store_etcd cdemo_store_client cdemo_formats LABELS store etcd multiprocess TIMEOUT 180)
  target_compile_definitions(store_etcd_cli_test PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
  add_dependencies(store_etcd_cli_test corrections_store)
endif()
if(CDEMO_HAVE_ETCD)
  cdemo_add_test(NAME store_gateways_test SOURCES store_gateways_test.cpp
    LIBS cdemo_store_etcd cdemo_store_client LABELS store etcd multiprocess TIMEOUT 240)
  target_compile_definitions(store_gateways_test PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
  add_dependencies(store_gateways_test corrections_store store_test_client)
endif()
# Client TLS to etcd: throwaway certificates made with openssl, one member with
# --client-cert-auth (issue 23).
if(CDEMO_HAVE_ETCD)
  cdemo_add_test(NAME store_etcd_tls_test SOURCES store_etcd_tls_test.cpp
    LIBS cdemo_store_etcd cdemo_store_client LABELS store etcd multiprocess TIMEOUT 120)
  target_compile_definitions(store_etcd_tls_test PRIVATE CDEMO_ETCD_SERVER="${CDEMO_ETCD_SERVER}")
  add_dependencies(store_etcd_tls_test corrections_store)
endif()
