plantar_add_host_test(NAME motor_driver_closed_loop SOURCES test_closed_loop.cpp
                      LIBS plantar::motor_driver plantar::hw_sim LABELS integration)

# Recorded sensor data for the QEMU replay test (tests/arm/test_motor_driver_replay.cpp): the host
# build runs the closed loop and writes ${PLANTAR_MCU_BINARY_ROOT}/replay/replay_data.hpp, which
# the MCU builds include; the recording (and its bit-exact host replay) is a host test too.
plantar_add_replay_recorder(NAME record_replay_data SOURCES record_replay_data.cpp
                            LIBS plantar::motor_driver plantar::hw_sim
                            OUTPUT replay_data.hpp TEST motor_driver_replay_recording
                            DEPENDS ${PLANTAR_SOURCE_DIR}/config/joint_m107.toml
                                    ${PLANTAR_SOURCE_DIR}/config/motor_driver.toml
                            COMMENT "Recording the closed-loop run the MCUs replay")
plantar_add_host_test(NAME motor_driver_faults SOURCES test_faults.cpp
                      LIBS plantar::motor_driver plantar::hw_sim LABELS integration)
plantar_add_host_test(NAME motor_driver_can_node SOURCES test_can_node.cpp
                      LIBS plantar::motor_driver plantar::hw_sim LABELS integration)
plantar_add_host_test(NAME motor_driver_parameters SOURCES test_parameters_doc.cpp
                      LIBS plantar::motor_driver)
target_compile_definitions(test_motor_driver_parameters PRIVATE
  PLANTAR_PARAMETERS_MD="${PLANTAR_SOURCE_DIR}/firmware/motor_driver/PARAMETERS.md")
plantar_add_host_test(NAME motor_driver_impedance SOURCES test_impedance.cpp
                      LIBS plantar::motor_driver plantar::hw_sim LABELS integration)
