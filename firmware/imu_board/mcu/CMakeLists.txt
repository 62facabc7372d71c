# The IMU board's images on the STM32G474 (m4f build; README.md "Board"): the standalone image,
# the application behind its bootloader (board id 3: built with PLANTAR_BOARD_IMU_STM32G474), and
# the bootloader (firmware/boot/mcu/bootloader_stm32g474.cpp with that define). The host build
# registers their no-heap checks (arm.m4f.noheap.*).
set(imu_libs plantar::imu_board plantar::boot)
if(PLANTAR_MCU STREQUAL "m4f")
  list(APPEND imu_libs plantar::hw_stm32g474)
endif()
plantar_add_g474_image(NAME imu_board_stm32g474 SOURCES main_stm32g474.cpp LIBS ${imu_libs}
                       DEFINITIONS PLANTAR_BOARD_IMU_STM32G474 FLASH_TARGET flash_imu_board_g474)
plantar_add_g474_image(NAME imu_board_stm32g474_app SOURCES main_stm32g474.cpp LIBS ${imu_libs}
                       LINKER_SCRIPT stm32g474_app.ld
                       DEFINITIONS PLANTAR_BOARD_IMU_STM32G474 PLANTAR_BEHIND_BOOTLOADER)
plantar_add_g474_image(NAME bootloader_imu_stm32g474
                       SOURCES ${PLANTAR_SOURCE_DIR}/firmware/boot/mcu/bootloader_stm32g474.cpp
                       LIBS ${imu_libs} LINKER_SCRIPT stm32g474_bootloader.ld
                       DEFINITIONS PLANTAR_BOARD_IMU_STM32G474)
plantar_add_g474_image(NAME bootloader_imu_stm32g474_smoke
                       SOURCES ${PLANTAR_SOURCE_DIR}/firmware/boot/mcu/bootloader_stm32g474.cpp
                       LIBS ${imu_libs} LINKER_SCRIPT stm32g474_bootloader.ld
                       DEFINITIONS PLANTAR_BOARD_IMU_STM32G474 PLANTAR_QEMU_SMOKE)
if(PLANTAR_MCU OR NOT PLANTAR_MCU_TESTS)
  return()
endif()
# The IMU bootloader's decision on QEMU: no image -> stays; a motor driver's G474 image (board 2)
# in its slot -> refused as the wrong board (the images of firmware/boot/mcu's checks).
set(imu_boot_elf ${PLANTAR_MCU_BINARY_ROOT}/m4f/bin/bootloader_imu_stm32g474_smoke.elf)
plantar_boot_check(bootloader_imu_stays_without_image ${imu_boot_elf} ""
                   "bootloader_imu_g474: staying in the bootloader: no image")
plantar_boot_check(bootloader_imu_refuses_a_motor_driver_image ${imu_boot_elf}
                   ${CMAKE_BINARY_DIR}/firmware/boot/mcu/g474_app_timing_committed.img
                   "bootloader_imu_g474: staying in the bootloader: wrong board")
