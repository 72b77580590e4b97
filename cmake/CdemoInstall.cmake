# install() rules and CPack Debian packages, one per role (docs/deployment.md).
#
# Layout, relative to the prefix (relocatable: programs find their QoS file at
# <bin>/../share/cdemo/qos/cdemo_qos.xml):
#   bin/                          the programs
#   share/cdemo/qos/              the QoS profiles
#   share/cdemo/scenarios/        the scenario files
#   share/cdemo/security/         make-certs.sh, and the governance it signs
#   share/cdemo/examples/         example corrections file
#   lib/systemd/system/           the units
#   lib/sysctl.d/                 net.core.rmem_max
#   ${CMAKE_INSTALL_FULL_SYSCONFDIR}/cdemo/   one settings file per program (/etc/cdemo
#                                 when the prefix is /usr)
set(CDEMO_SHARE ${CMAKE_INSTALL_DATADIR}/cdemo)
set(CDEMO_ETC ${CMAKE_INSTALL_FULL_SYSCONFDIR}/cdemo)
set(CDEMO_STATE_DIR /var/lib/cdemo)

install(TARGETS robot_agent cdemo_replay_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  COMPONENT robot)
install(TARGETS teacher_station cdemo_experiment cdemo_policy_bounds cdemo_sweep
  cdemo_perception_model RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  COMPONENT station)
install(TARGETS corrections_store RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT store)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/qos/ DESTINATION ${CDEMO_SHARE}/qos
  COMPONENT common FILES_MATCHING PATTERN "*.xml")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CDEMO_SHARE}/scenarios
  COMPONENT common FILES_MATCHING PATTERN "*.yaml")
install(FILES ${PROJECT_SOURCE_DIR}/docs/examples/corrections.json
  DESTINATION ${CDEMO_SHARE}/examples COMPONENT common)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/deploy/security/make-certs.sh
  DESTINATION ${CDEMO_SHARE}/security COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/security/governance.xml
  DESTINATION ${CDEMO_SHARE}/security COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/sysctl/60-cdemo.conf DESTINATION lib/sysctl.d
  COMPONENT common)

# Units and settings name the installed paths.
set(CDEMO_BINDIR_FULL ${CMAKE_INSTALL_FULL_BINDIR})
set(CDEMO_SHARE_FULL ${CMAKE_INSTALL_FULL_DATADIR}/cdemo)
set(CDEMO_ETC_FULL ${CDEMO_ETC})
foreach(unit corrections_store.service robot_agent@.service cdemo-discovery.service)
  configure_file(${PROJECT_SOURCE_DIR}/deploy/systemd/${unit}.in
    ${PROJECT_BINARY_DIR}/deploy/systemd/${unit} @ONLY)
endforeach()
foreach(ini corrections_store.ini robot_agent.ini teacher_station.ini discovery.env)
  configure_file(${PROJECT_SOURCE_DIR}/deploy/etc/${ini}.in
    ${PROJECT_BINARY_DIR}/deploy/etc/${ini} @ONLY)
endforeach()
set(CDEMO_UNITS ${PROJECT_BINARY_DIR}/deploy/systemd)
install(FILES ${CDEMO_UNITS}/corrections_store.service DESTINATION lib/systemd/system
  COMPONENT store)
install(FILES ${CDEMO_UNITS}/robot_agent@.service DESTINATION lib/systemd/system
  COMPONENT robot)
install(FILES ${CDEMO_UNITS}/cdemo-discovery.service DESTINATION lib/systemd/system
  COMPONENT discovery)
install(FILES ${PROJECT_BINARY_DIR}/deploy/etc/corrections_store.ini DESTINATION ${CDEMO_ETC}
  COMPONENT store)
install(FILES ${PROJECT_BINARY_DIR}/deploy/etc/robot_agent.ini DESTINATION ${CDEMO_ETC}
  COMPONENT robot)
install(FILES ${PROJECT_BINARY_DIR}/deploy/etc/teacher_station.ini DESTINATION ${CDEMO_ETC}
  COMPONENT station)
install(FILES ${PROJECT_BINARY_DIR}/deploy/etc/discovery.env DESTINATION ${CDEMO_ETC}
  COMPONENT discovery)

# --- Debian packages: cdemo-common, cdemo-robot, cdemo-station, cdemo-store, cdemo-discovery.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cdemo)
set(CPACK_PACKAGE_VENDOR "cdemo team")
set(CPACK_PACKAGE_CONTACT "cdemo team <cdemo@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Corrective demonstration for Nao soccer robots")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_COMPONENTS_ALL common robot station store discovery)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)
foreach(comp common robot station store discovery)
  string(TOUPPER ${comp} COMP)
  set(CPACK_DEBIAN_${COMP}_PACKAGE_NAME cdemo-${comp})
  set(CPACK_COMPONENT_${COMP}_DESCRIPTION "cdemo: ${comp}")
  if(NOT comp STREQUAL "common")
    set(CPACK_COMPONENT_${COMP}_DEPENDS common)
  endif()
  set(extra "")
  if(EXISTS ${PROJECT_SOURCE_DIR}/deploy/debian/${comp}/postinst)
    list(APPEND extra ${PROJECT_SOURCE_DIR}/deploy/debian/${comp}/postinst)
  endif()
  # The settings files are conffiles: an upgrade keeps the operator's edits.
  set(conf_store corrections_store.ini)
  set(conf_robot robot_agent.ini)
  set(conf_station teacher_station.ini)
  set(conf_discovery discovery.env)
  if(DEFINED conf_${comp})
    file(WRITE ${PROJECT_BINARY_DIR}/deploy/debian/${comp}/conffiles "${CDEMO_ETC}/${conf_${comp}}\n")
    list(APPEND extra ${PROJECT_BINARY_DIR}/deploy/debian/${comp}/conffiles)
  endif()
  set(CPACK_DEBIAN_${COMP}_PACKAGE_CONTROL_EXTRA "${extra}")
endforeach()
set(CPACK_COMPONENT_COMMON_DESCRIPTION
  "cdemo: QoS profiles, scenarios, certificate script, sysctl entry")
set(CPACK_COMPONENT_ROBOT_DESCRIPTION "cdemo: robot_agent, cdemo_replay, robot_agent@.service")
set(CPACK_COMPONENT_STATION_DESCRIPTION "cdemo: teacher_station, cdemo_experiment, cdemo_policy_bounds, cdemo_sweep, cdemo_perception_model")
set(CPACK_COMPONENT_STORE_DESCRIPTION "cdemo: corrections_store, corrections_store.service")
set(CPACK_COMPONENT_DISCOVERY_DESCRIPTION
  "cdemo: a Fast DDS discovery server unit for networks without multicast")
# Shell tools the scripts and units call; shared libraries come from dpkg-shlibdeps.
set(CPACK_DEBIAN_COMMON_PACKAGE_DEPENDS "openssl, procps")
set(CPACK_DEBIAN_DISCOVERY_PACKAGE_DEPENDS "fastdds-tools")
# The etcd engine (--backend etcd): the server on the cluster hosts, etcdctl for the
# runbook (docs/deployment.md); libgrpc++ comes in through the shared-library Depends.
set(CPACK_DEBIAN_STORE_PACKAGE_RECOMMENDS "sqlite3, etcd-server, etcd-client")
include(CPack)
