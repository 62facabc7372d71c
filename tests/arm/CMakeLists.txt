# MCU-only tests: the runtime itself (instruction counter calibration, failure propagation).
plantar_add_arm_test(NAME instruction_counter_calibration SOURCES test_instruction_counter.cpp
                     ON_COUNT_MACHINE)
# Must fail: proves that a failing MCU test turns the run red (WILL_FAIL inverts the result).
plantar_add_arm_test(NAME deliberate_failure WILL_FAIL
                     SOURCES deliberate_failure.cpp ${PLANTAR_SOURCE_DIR}/tests/support/mcu_test_main.cpp
                     LIBS plantar::test_support)
