# Hardware abstraction. The MCU runtime (startup, vector table, semihosting, instruction counter)
# is built in the MCU builds only.
if(PLANTAR_MCU)
  add_subdirectory(mcu)
endif()
