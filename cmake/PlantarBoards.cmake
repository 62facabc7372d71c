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
