# The STM32F405 motor-driver image (m4f build only) and its QEMU smoke variant.
#   motor_driver_stm32f405.elf/.bin/.hex: the image to flash (flash_motor_driver programs it)
#   motor_driver_stm32f405_smoke.elf: the same source with -DPLANTAR_QEMU_SMOKE, run on
#     netduinoplus2 by the host build's ctest (arm.m4f.motor_driver_stm32f405_smoke, label arm)
# Both are checked to link no heap (arm.m4f.noheap.*). See ../FLASHING.md.
include(PlantarStm32)

set(image_libs plantar::motor_driver)
if(PLANTAR_MCU STREQUAL "m4f")
  list(APPEND image_libs plantar::hw_stm32f405)
endif()

plantar_add_stm32_image(NAME motor_driver_stm32f405 SOURCES main_stm32f405.cpp
                        LIBS ${image_libs} FLASH_TARGET flash_motor_driver)
plantar_add_stm32_image(NAME motor_driver_stm32f405_smoke SOURCES main_stm32f405.cpp
                        LIBS ${image_libs} DEFINITIONS PLANTAR_QEMU_SMOKE QEMU_SMOKE_TEST)

# The application behind the bootloader (firmware/boot/mcu): linked at 0x08008200, after the
# image header region of the slot; the host build wraps its .bin into an image for plantar-flash.
set(app_ld ${PLANTAR_SOURCE_DIR}/hw/mcu/boards/stm32f405_app.ld)
plantar_add_stm32_image(NAME motor_driver_stm32f405_app SOURCES main_stm32f405.cpp
                        LIBS ${image_libs} LINKER_SCRIPT ${app_ld}
                        DEFINITIONS PLANTAR_BEHIND_BOOTLOADER)
plantar_add_stm32_image(NAME motor_driver_stm32f405_app_smoke SOURCES main_stm32f405.cpp
                        LIBS ${image_libs} LINKER_SCRIPT ${app_ld}
                        DEFINITIONS PLANTAR_BEHIND_BOOTLOADER PLANTAR_QEMU_SMOKE)

# The STM32G474 board (CAN FD, hw/mcu/stm32g474): the image, the image behind the bootloader,
# and the QEMU timing image (the same handlers on netduinoplus2 with the G474 registers in a
# register file: the control path runs right, arm.m4f.motor_driver_stm32g474_timing).
set(g474_libs plantar::motor_driver)
set(g474_qemu_libs plantar::motor_driver)
if(PLANTAR_MCU STREQUAL "m4f")
  list(APPEND g474_libs plantar::hw_stm32g474)
  list(APPEND g474_qemu_libs plantar::hw_stm32g474_qemu)
endif()
plantar_add_g474_image(NAME motor_driver_stm32g474 SOURCES main_stm32g474.cpp LIBS ${g474_libs}
                       FLASH_TARGET flash_motor_driver_g474)
plantar_add_g474_image(NAME motor_driver_stm32g474_app SOURCES main_stm32g474.cpp
                       LIBS ${g474_libs} LINKER_SCRIPT stm32g474_app.ld
                       DEFINITIONS PLANTAR_BEHIND_BOOTLOADER)
plantar_add_g474_image(NAME motor_driver_stm32g474_timing SOURCES main_stm32g474.cpp
                       LIBS ${g474_qemu_libs} DEFINITIONS PLANTAR_QEMU_TIMING
                       QEMU_TIMING_TEST)
# The same run with the issue's bars enforced (current-loop ISR <= 1500, joint ISR <= 2000
# instructions): label bench, collected by ./plantar bench.
plantar_add_g474_image(NAME motor_driver_stm32g474_timing_bars SOURCES main_stm32g474.cpp
                       LIBS ${g474_qemu_libs} DEFINITIONS PLANTAR_QEMU_TIMING PLANTAR_TIMING_BARS
                       QEMU_TIMING_BENCH)
