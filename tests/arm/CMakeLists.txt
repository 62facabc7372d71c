# MCU-only tests: the runtime itself (instruction counter calibration, failure propagation).
plantar_add_arm_test(NAME instruction_counter_calibration SOURCES test_instruction_counter.cpp
                     ON_COUNT_MACHINE)
# Must fail: proves that a failing MCU test turns the run red (WILL_FAIL inverts the result).
plantar_add_arm_test(NAME deliberate_failure WILL_FAIL
                     SOURCES deliberate_failure.cpp ${PLANTAR_SOURCE_DIR}/tests/support/mcu_test_main.cpp
                     LIBS plantar::test_support)

# Must fail: an ELF that does call malloc (newlib's nosys _sbrk supplies a heap) proves that the
# no-heap check does catch one.
if(PLANTAR_MCU)
  _plantar_mcu_executable(heap_user heap_user.cpp)
  target_link_options(heap_user PRIVATE --specs=nosys.specs -Wl,--defsym=end=__bss_end)
elseif(PLANTAR_MCU_TESTS)
  foreach(kind ${PLANTAR_MCU_KINDS})
    add_test(NAME arm.${kind}.noheap_check_catches_malloc
             COMMAND ${CMAKE_COMMAND} -DNM=${PLANTAR_ARM_NM} -DSIZE=${PLANTAR_ARM_SIZE}
                     -DELF=${PLANTAR_MCU_BINARY_ROOT}/${kind}/bin/heap_user.elf
                     -P ${PLANTAR_CMAKE_DIR}/check_no_heap.cmake)
    set_tests_properties(arm.${kind}.noheap_check_catches_malloc PROPERTIES LABELS arm WILL_FAIL TRUE)
  endforeach()
endif()

# QEMU instruction counts (label bench): ./plantar bench collects their BENCH records.
plantar_add_arm_bench(NAME bench_quaternion SOURCES bench_quaternion.cpp LIBS plantar::common)
plantar_add_arm_bench(NAME bench_common_control SOURCES bench_common_control.cpp LIBS plantar::common)

# Motor driver on recorded sim data (issue 5): replay_data.hpp comes from the host build
# (tests/motor_driver/record_replay_data.cpp writes it to <host build>/mcu/replay/, the parent of
# this MCU build's directory, before the MCU builds start). The library is linked exactly as the
# image links it (built with -ffp-contract=off, so it rounds as the host build does).
plantar_add_replay_arm_targets(DATA replay_data.hpp
                               TEST motor_driver_replay TEST_SOURCE test_motor_driver_replay.cpp
                               BENCH bench_motor_driver BENCH_SOURCE bench_motor_driver.cpp
                               LIBS plantar::motor_driver)
# IMU board on recorded SPI traffic (issue 6): imu_replay_data.hpp from
# tests/imu_board/record_imu_replay.cpp, the same way.
plantar_add_replay_arm_targets(DATA imu_replay_data.hpp
                               TEST imu_board_replay TEST_SOURCE test_imu_board_replay.cpp
                               BENCH bench_imu_board BENCH_SOURCE bench_imu_board.cpp
                               LIBS plantar::imu_board)

# The LM3S6965 IMU-board SPI port (hw/mcu/lm3s6965) against QEMU's PL022 and GPIO models.
plantar_add_arm_test(NAME lm3s6965_imu_spi KINDS m3
                     SOURCES test_lm3s6965_imu_spi.cpp ${PLANTAR_SOURCE_DIR}/tests/support/mcu_test_main.cpp
                     LIBS plantar::test_support plantar::hw_lm3s6965)

# The motor driver's impedance mode (issue 25): the joint loop's law, crossfade and gain slew on
# the host (label unit) and on QEMU (label arm), the same source.
plantar_add_dual_test(NAME motor_impedance SOURCES test_motor_impedance.cpp LIBS plantar::motor_driver)
