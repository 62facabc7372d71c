# DDS-Security (host/dds/SECURITY.md): the secure loopback configuration against authenticated,
# subscribe-only, impostor and unsecured peers in a second process (label dds). The PKI is made
# at test time by gen_test_pki.sh (openssl) and removed afterwards.
find_program(PLANTAR_OPENSSL openssl)
if(NOT PLANTAR_OPENSSL)
  message(STATUS "dds security test: openssl not found, not built")
  return()
endif()
add_executable(dds_security_peer dds_security_peer.cpp)
target_link_libraries(dds_security_peer PRIVATE plantar::dds)
plantar_host_warnings(dds_security_peer)
plantar_add_host_test(NAME dds_security SOURCES test_dds_security.cpp LIBS plantar::dds
                      LABELS dds TIMEOUT 120)
target_compile_definitions(test_dds_security PRIVATE
  PLANTAR_DDS_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  PLANTAR_GEN_TEST_PKI="${CMAKE_CURRENT_SOURCE_DIR}/gen_test_pki.sh"
  PLANTAR_DDS_SECURE_CONFIG="${PLANTAR_SOURCE_DIR}/config/cyclonedds-secure-loopback.xml"
  PLANTAR_DDS_LOOPBACK="${PLANTAR_DDS_LOOPBACK_CONFIG}"
  PLANTAR_DDS_SECURITY_PEER="$<TARGET_FILE:dds_security_peer>")
add_dependencies(test_dds_security dds_security_peer)
# One DDS domain per run (from the pid), but the ports of unicast discovery are shared: not in
# parallel with the other DDS tests.
set_tests_properties(dds.dds_security PROPERTIES RESOURCE_LOCK plantar_dds)
