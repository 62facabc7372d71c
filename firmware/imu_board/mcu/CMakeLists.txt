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
