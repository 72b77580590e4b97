# Deployment: the installed tree works without the source tree (label deploy).
add_test(NAME deploy_install_tree
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_tree_test.sh ${PROJECT_BINARY_DIR} 221)
set_tests_properties(deploy_install_tree PROPERTIES LABELS deploy TIMEOUT 240
  SKIP_RETURN_CODE 77)

# DDS Security with real processes: who may read, submit and answer (label security).
add_test(NAME deploy_security
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
    222 $<TARGET_FILE:rogue_submitter>)
set_tests_properties(deploy_security PROPERTIES LABELS "security;deploy" TIMEOUT 300
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Store, two robots, a teacher and a discovery server in network namespaces: multicast,
# a partitioned robot, the store cut off, multicast blocked and the discovery server
# (label netns). Skipped (77) where namespaces cannot be made.
add_test(NAME deploy_netns
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} 226)
set_tests_properties(deploy_netns PROPERTIES LABELS "netns;deploy" TIMEOUT 240
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The shipped discovery-server client profile with the real fast-discovery-server.
add_test(NAME deploy_discovery_server
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server_test.sh ${PROJECT_BINARY_DIR}
    ${PROJECT_SOURCE_DIR} 224 18811)
set_tests_properties(deploy_discovery_server PROPERTIES LABELS deploy TIMEOUT 120
  SKIP_RETURN_CODE 77)

# corrections_store status: exit 0 healthy, 2 unreachable.
add_test(NAME deploy_store_status
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/store_status_test.sh ${PROJECT_BINARY_DIR} 225)
set_tests_properties(deploy_store_status PROPERTIES LABELS deploy TIMEOUT 120)

# A plain DDS program that writes one retract or revert on the topic it is told: what
# a rogue robot would try (deploy_security).
add_executable(rogue_submitter rogue_submitter.cpp)
target_link_libraries(rogue_submitter PRIVATE cdemo_dds cdemo_util CLI11::CLI11 cdemo_warnings)

# Three etcd members in network namespaces: a cut-off minority commits nothing, the
# majority goes on, the minority catches up when healed (label netns, issue 23).
add_test(NAME deploy_etcd_partition
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/etcd_partition_test.sh ${PROJECT_BINARY_DIR}
    ${PROJECT_SOURCE_DIR} 227 "${CDEMO_ETCD_SERVER}")
set_tests_properties(deploy_etcd_partition PROPERTIES LABELS "netns;deploy;etcd" TIMEOUT 180
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
