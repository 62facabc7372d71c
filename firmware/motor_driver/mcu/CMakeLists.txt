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
# The application compiled once more for this board: the board id and slot size it reports
# (parameter 0x1008, firmware/boot/include/plantar/boot/board_layout.hpp) are the G474's.
set(g474_libs plantar_motor_driver_g474)
set(g474_qemu_libs plantar_motor_driver_g474)
if(PLANTAR_MCU STREQUAL "m4f")
  get_target_property(md_sources plantar_motor_driver SOURCES)
  get_target_property(md_dir plantar_motor_driver SOURCE_DIR)
  list(TRANSFORM md_sources PREPEND ${md_dir}/)
  add_library(plantar_motor_driver_g474 STATIC ${md_sources})
  foreach(p INCLUDE_DIRECTORIES COMPILE_OPTIONS COMPILE_DEFINITIONS LINK_LIBRARIES)
    set_property(TARGET plantar_motor_driver_g474 PROPERTY ${p}
                 $<TARGET_PROPERTY:plantar_motor_driver,${p}>)
  endforeach()
  foreach(p INTERFACE_INCLUDE_DIRECTORIES INTERFACE_COMPILE_DEFINITIONS INTERFACE_LINK_LIBRARIES)
    set_property(TARGET plantar_motor_driver_g474 PROPERTY ${p}
                 $<TARGET_PROPERTY:plantar_motor_driver,${p}>)
  endforeach()
  target_compile_definitions(plantar_motor_driver_g474 PUBLIC PLANTAR_BOARD_STM32G474)
  add_dependencies(plantar_motor_driver_g474 plantar_motor_driver_config)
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
# Start-up faults on QEMU (the same register file): a current sensor 252 counts off mid-scale
# (BoardFault 1) and a gate-driver FAULT (BoardFault 3) keep the bridge off with their codes.
plantar_add_g474_image(NAME motor_driver_stm32g474_bad_offset SOURCES main_stm32g474.cpp
                       LIBS ${g474_qemu_libs} QEMU_TIMING_TEST
                       DEFINITIONS PLANTAR_QEMU_TIMING PLANTAR_QEMU_START_FAULT=1)
plantar_add_g474_image(NAME motor_driver_stm32g474_gate_fault SOURCES main_stm32g474.cpp
                       LIBS ${g474_qemu_libs} QEMU_TIMING_TEST
                       DEFINITIONS PLANTAR_QEMU_TIMING PLANTAR_QEMU_START_FAULT=3)
# The timing run behind the bootloader: the slot image the G474 bootloader's QEMU check starts.
plantar_add_g474_image(NAME motor_driver_stm32g474_app_timing SOURCES main_stm32g474.cpp
                       LIBS ${g474_qemu_libs} LINKER_SCRIPT stm32g474_app.ld
                       DEFINITIONS PLANTAR_QEMU_TIMING PLANTAR_BEHIND_BOOTLOADER)
