# The motor driver's bootloader image for the STM32F405 (m4f build) and its QEMU checks
# (host build): alone it stays (no image), with a valid image loaded into the slot it starts the
# application, with a corrupted one it stays.
include(PlantarStm32)
set(boot_libs plantar::boot plantar::motor_driver)
if(PLANTAR_MCU STREQUAL "m4f")
  list(APPEND boot_libs plantar::hw_stm32f405)
endif()
set(boot_ld ${PLANTAR_SOURCE_DIR}/hw/mcu/boards/stm32f405_bootloader.ld)
plantar_add_stm32_image(NAME bootloader_stm32f405 SOURCES bootloader_stm32f405.cpp
                        LIBS ${boot_libs} LINKER_SCRIPT ${boot_ld})
plantar_add_stm32_image(NAME bootloader_stm32f405_smoke SOURCES bootloader_stm32f405.cpp
                        LIBS ${boot_libs} LINKER_SCRIPT ${boot_ld} DEFINITIONS PLANTAR_QEMU_SMOKE)

# The STM32G474 bootloader (CAN FD): the same protocol, board id 2, the G474 slot
# (board_layout.hpp). Its application is built with the same board id (firmware/motor_driver/mcu).
set(g474_boot_libs plantar::boot plantar_motor_driver_g474)
if(PLANTAR_MCU STREQUAL "m4f")
  list(APPEND g474_boot_libs plantar::hw_stm32g474)
endif()
plantar_add_g474_image(NAME bootloader_stm32g474 SOURCES bootloader_stm32g474.cpp
                       LIBS ${g474_boot_libs} LINKER_SCRIPT stm32g474_bootloader.ld
                       DEFINITIONS PLANTAR_BOARD_STM32G474)
plantar_add_g474_image(NAME bootloader_stm32g474_smoke SOURCES bootloader_stm32g474.cpp
                       LIBS ${g474_boot_libs} LINKER_SCRIPT stm32g474_bootloader.ld
                       DEFINITIONS PLANTAR_BOARD_STM32G474 PLANTAR_QEMU_SMOKE)

if(PLANTAR_MCU OR NOT PLANTAR_MCU_TESTS)
  return()
endif()
# Host build: images of the application smoke variant as the slot holds them after an update
# (commit word programmed), one intact and one with a payload byte flipped, for QEMU's loader.
set(m4f_bin ${PLANTAR_MCU_BINARY_ROOT}/m4f/bin)
set(app_img ${CMAKE_CURRENT_BINARY_DIR}/app_smoke_committed.img)
set(bad_img ${CMAKE_CURRENT_BINARY_DIR}/app_smoke_corrupted.img)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_target(plantar_bootloader_test_images ALL
  COMMAND $<TARGET_FILE:plantar-mkimage> --board 1 --version ${PROJECT_VERSION}
          ${m4f_bin}/motor_driver_stm32f405_app_smoke.bin ${CMAKE_CURRENT_BINARY_DIR}/app_smoke.img
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/slot_images.py
          ${CMAKE_CURRENT_BINARY_DIR}/app_smoke.img ${app_img} ${bad_img}
  BYPRODUCTS ${app_img} ${bad_img}
  COMMENT "Slot images of the application smoke variant for the bootloader's QEMU checks"
  VERBATIM)
add_dependencies(plantar_bootloader_test_images plantar-mkimage)
if(TARGET mcu_m4f)
  add_dependencies(plantar_bootloader_test_images mcu_m4f)
endif()
# One QEMU run of a bootloader smoke ELF, with IMAGE (or none) loaded into the slot, passing
# when its output matches REGEX.
function(plantar_boot_check name elf image regex)
  set(load)
  if(image)
    set(load -device loader,file=${image},addr=0x08008000)  # the slot on every board
  endif()
  add_test(NAME arm.m4f.${name} COMMAND ${PLANTAR_QEMU_RUNNER} netduinoplus2 ${elf} ${load})
  set_tests_properties(arm.m4f.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}" LABELS arm
                       TIMEOUT ${PLANTAR_QEMU_TIMEOUT_S})
endfunction()
set(boot_elf ${m4f_bin}/bootloader_stm32f405_smoke.elf)
plantar_boot_check(bootloader_stays_without_image ${boot_elf} "" "staying in the bootloader: no image")
plantar_boot_check(bootloader_starts_a_valid_image ${boot_elf} ${app_img} "motor_driver_smoke: PASS")
plantar_boot_check(bootloader_rejects_a_corrupted_image ${boot_elf} ${bad_img}
                   "staying in the bootloader: payload CRC mismatch")

# The G474 bootloader's decision on QEMU (no FDCAN there): no image -> stays; the G474 timing
# application committed in the slot -> starts it (its run prints the control path's PASS); an
# F405 image -> refused (wrong board); a corrupted G474 image -> refused.
set(g474_img ${CMAKE_CURRENT_BINARY_DIR}/g474_app_timing.img)
set(g474_ok ${CMAKE_CURRENT_BINARY_DIR}/g474_app_timing_committed.img)
set(g474_bad ${CMAKE_CURRENT_BINARY_DIR}/g474_app_timing_corrupted.img)
add_custom_target(plantar_g474_bootloader_test_images ALL
  COMMAND $<TARGET_FILE:plantar-mkimage> --board 2 --version ${PROJECT_VERSION}
          ${m4f_bin}/motor_driver_stm32g474_app_timing.bin ${g474_img}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/slot_images.py ${g474_img} ${g474_ok}
          ${g474_bad}
  BYPRODUCTS ${g474_ok} ${g474_bad}
  COMMENT "Slot images of the G474 timing application for the G474 bootloader's QEMU checks"
  VERBATIM)
add_dependencies(plantar_g474_bootloader_test_images plantar-mkimage plantar_bootloader_test_images)
set(g474_boot_elf ${m4f_bin}/bootloader_stm32g474_smoke.elf)
plantar_boot_check(bootloader_g474_stays_without_image ${g474_boot_elf} ""
                   "staying in the bootloader: no image")
plantar_boot_check(bootloader_g474_starts_a_valid_image ${g474_boot_elf} ${g474_ok}
                   "g474_timing: control path PASS")
plantar_boot_check(bootloader_g474_refuses_an_f405_image ${g474_boot_elf} ${app_img}
                   "staying in the bootloader: wrong board")
plantar_boot_check(bootloader_g474_rejects_a_corrupted_image ${g474_boot_elf} ${g474_bad}
                   "staying in the bootloader: payload CRC mismatch")
