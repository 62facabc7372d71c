# CAN unit tests (host). The vcan integration tests are in tests/vcan/, fuzzers in tests/fuzz/.
plantar_add_host_test(NAME can_codec SOURCES test_codec.cpp LIBS plantar::can_defs LABELS unit
                      FIRMWARE_WARNINGS)
plantar_add_host_test(NAME can_e2e SOURCES test_e2e.cpp LIBS plantar::can_defs LABELS unit
                      FIRMWARE_WARNINGS)
plantar_add_host_test(NAME can_bus_load SOURCES test_bus_load.cpp LIBS plantar::can_defs LABELS unit)
plantar_add_host_test(NAME can_candump_log SOURCES test_candump_log.cpp LIBS plantar::can LABELS unit)
plantar_add_host_test(NAME can_transport_logic SOURCES test_transport_logic.cpp LIBS plantar::can
                      LABELS unit)
foreach(t can_codec can_bus_load)
  if(TARGET test_${t})
    target_compile_definitions(test_${t} PRIVATE PLANTAR_CAN_DBC_PATH="${PLANTAR_CAN_DBC}")
  endif()
endforeach()
if(TARGET test_can_bus_load)
  target_compile_definitions(test_can_bus_load PRIVATE
    PLANTAR_PLANTARD_TOML="${PLANTAR_SOURCE_DIR}/config/plantard.toml")
endif()

# A short libFuzzer run of every fuzz target, 1 s each (tests/fuzz/run_fuzz.sh, docs/fuzzing.md;
# `./plantar fuzz` runs them longer). Most of the time is the first build of the targets.
# Skipped (exit 77) where clang's libFuzzer is missing.
if(NOT PLANTAR_MCU)
  add_test(NAME fuzz.all_short
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../fuzz/run_fuzz.sh --time 1 --build-dir ${CMAKE_BINARY_DIR}/fuzz)
  # The lock keeps vcan timing honest (beside this build, vcan.daemon_end_to_end failed here).
  # COST: it starts first, while the other slot runs the short tests, and the vcan tests (COST
  # 50) follow it one by one on an otherwise idle machine.
  set_tests_properties(fuzz.all_short PROPERTIES LABELS fuzz TIMEOUT 900 SKIP_RETURN_CODE 77
                                          RESOURCE_LOCK plantar_vcan COST 100)
endif()
plantar_add_host_test(NAME can_joint_command SOURCES test_joint_command.cpp LIBS plantar::can
                      LABELS unit)
# The same hand-computed impedance frame through an independent DBC reader (python3-canmatrix).
if(NOT PLANTAR_MCU)
  add_test(NAME unit.can_impedance_frame_canmatrix
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_impedance_frame_canmatrix.py
                   ${PLANTAR_CAN_DBC})
  set_tests_properties(unit.can_impedance_frame_canmatrix PROPERTIES LABELS unit)
endif()
