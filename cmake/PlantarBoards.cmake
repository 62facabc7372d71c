# The MCU targets: one place for each board's facts (CPU flags, memory map, QEMU machine, clock).
#
# m4f: STM32F405 (ODrive-class motor driver), Cortex-M4F hard-float; QEMU netduinoplus2, 168 MHz.
# m3:  Cortex-M3 without FPU (PSoC 5LP class IMU board); tests run on QEMU lm3s6965evb. QEMU 7.2's
#      Stellaris model gives SysTick no clock ("Timer with period zero"), so M3 instruction counts
#      run the same ELF on netduino2 (STM32F205, Cortex-M3, 120 MHz, flash aliased at 0 and SRAM at
#      0x20000000 like the LM3S6965 map the ELF is linked for).
set(PLANTAR_MCU_KINDS m4f m3)

function(plantar_board_info kind)
  if(kind STREQUAL "m4f")
    set(cpu_flags -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
    set(linker_script stm32f405.ld)
    set(qemu_machine netduinoplus2)
    set(count_machine netduinoplus2)
    set(clock_hz 168000000)
    set(target_name cortex-m4f)
  elseif(kind STREQUAL "m3")
    set(cpu_flags -mcpu=cortex-m3 -mthumb -mfloat-abi=soft)
    set(linker_script lm3s6965.ld)
    set(qemu_machine lm3s6965evb)
    set(count_machine netduino2)
    set(clock_hz 120000000)
    set(target_name cortex-m3)
  else()
    message(FATAL_ERROR "Unknown MCU kind '${kind}' (valid: ${PLANTAR_MCU_KINDS})")
  endif()
  foreach(v cpu_flags linker_script qemu_machine count_machine clock_hz target_name)
    set(PLANTAR_BOARD_${v} "${${v}}" PARENT_SCOPE)
  endforeach()
endfunction()

# ---- STM32G474 images (CAN FD motor driver; RM0440) --------------------------------------
# The G474 is a Cortex-M4F like the F405: its images are built in the m4f MCU build with the
# same CPU flags, linked for its own memory map (hw/mcu/boards/stm32g474*.ld: 512 KiB flash, the
# last 4 KiB for parameters, 128 KiB contiguous SRAM). QEMU has no G474 machine: only images
# built for the register file (QEMU_TIMING_TEST) run there, on netduinoplus2, for timing.
#
#   plantar_add_g474_image(NAME n SOURCES ... LIBS ... [DEFINITIONS ...] [LINKER_SCRIPT file]
#                          [FLASH_TARGET t] [QEMU_TIMING_TEST] [QEMU_TIMING_BENCH])
# Built by plantar_add_stm32_image (PlantarStm32.cmake: bin/n.elf/.bin/.hex, the flash/RAM
# report, the heap checks; FLASH_TARGET programs it over SWD with openocd target/stm32g4x.cfg,
# needs a board). QEMU_TIMING_TEST: arm.m4f.n (label arm) on netduinoplus2;
# QEMU_TIMING_BENCH: armbench.m4f.n (label bench, as plantar_add_arm_bench).
set(PLANTAR_G474_OPENOCD_TARGET target/stm32g4x.cfg CACHE STRING "openocd target for the G474")

function(plantar_add_g474_image)
  cmake_parse_arguments(I "QEMU_TIMING_TEST;QEMU_TIMING_BENCH" "NAME;FLASH_TARGET;LINKER_SCRIPT"
                        "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  if(NOT I_LINKER_SCRIPT)
    set(I_LINKER_SCRIPT stm32g474.ld)
  endif()
  include(PlantarStm32)
  # The STM32 image rules (objcopy, flash/RAM report, heap checks, openocd) with the G474's
  # linker script and openocd target (this scope's variable shadows the F405's cache entry).
  set(PLANTAR_OPENOCD_TARGET ${PLANTAR_G474_OPENOCD_TARGET})
  set(options)
  if(I_QEMU_TIMING_TEST)
    list(APPEND options QEMU_SMOKE_TEST)
  endif()
  if(I_FLASH_TARGET)
    list(APPEND options FLASH_TARGET ${I_FLASH_TARGET})
  endif()
  plantar_add_stm32_image(NAME ${I_NAME} SOURCES ${I_SOURCES} LIBS ${I_LIBS}
                          DEFINITIONS ${I_DEFINITIONS} ${options}
                          LINKER_SCRIPT ${PLANTAR_SOURCE_DIR}/hw/mcu/boards/${I_LINKER_SCRIPT})
  if(I_QEMU_TIMING_BENCH AND NOT PLANTAR_MCU AND PLANTAR_MCU_TESTS)
    plantar_board_info(m4f)
    add_test(NAME armbench.m4f.${I_NAME}
             COMMAND ${PLANTAR_QEMU_RUNNER} ${PLANTAR_BOARD_count_machine}
                     ${PLANTAR_MCU_BINARY_ROOT}/m4f/bin/${I_NAME}.elf)
    set_tests_properties(armbench.m4f.${I_NAME} PROPERTIES LABELS bench TIMEOUT 600)
  endif()
endfunction()
