# plantard's logic without buses or DDS (the end-to-end test is tests/vcan/vcan_daemon.cpp).
plantar_add_host_test(NAME plantard_logic SOURCES test_plantard_logic.cpp LIBS plantar::plantard)
if(TARGET test_plantard_logic)
  target_compile_definitions(test_plantard_logic PRIVATE
    PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
endif()
plantar_add_host_test(NAME plantard_threads SOURCES test_daemon_threads.cpp
                      LIBS plantar::plantard plantar::cli LABELS integration TIMEOUT 60)
if(TARGET test_plantard_threads)
  target_compile_definitions(test_plantard_threads PRIVATE
    PLANTAR_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}" PLANTAR_DDS_LOOPBACK="${PLANTAR_DDS_LOOPBACK_CONFIG}"
    PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
endif()
plantar_add_host_test(NAME plantard_foot_estimators SOURCES test_foot_estimators.cpp
                      LIBS plantar::plantard plantar::sim LABELS unit)
plantar_add_host_test(NAME plantard_mpc_trackers SOURCES test_mpc_trackers.cpp
                      LIBS plantar::plantard LABELS unit)
if(TARGET test_plantard_mpc_trackers)
  target_compile_definitions(test_plantard_mpc_trackers PRIVATE
    PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
endif()
# The command line's bad values: exit 2 and the option named, nothing opened.
add_test(NAME unit.plantard_bad_usage
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plantard_bad_usage.sh $<TARGET_FILE:plantard>)
set_tests_properties(unit.plantard_bad_usage PROPERTIES LABELS unit TIMEOUT 30)
# The walking component ([locomotion]) on hand-made joint states and TrunkImu frames.
plantar_add_host_test(NAME plantard_locomotion_bridge SOURCES test_locomotion_bridge.cpp
                      LIBS plantar::plantard LABELS unit)
if(TARGET test_plantard_locomotion_bridge)
  target_compile_definitions(test_plantard_locomotion_bridge PRIVATE
    PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
endif()
# Issue 26: the SoftFoot mounting calibration kept on disk across a restart.
plantar_add_host_test(NAME plantard_foot_calibration_file SOURCES test_foot_calibration_file.cpp
                      LIBS plantar::plantard plantar::sim LABELS unit)
