# Register-level STM32G474 port (RM0440): FDCAN, TIM1 PWM, dual-ADC injected sampling with
# offset calibration, DRV8323 gate driver, SPI encoders, clocks, IWDG, flash.
#
#   plantar_hw_stm32g474_drivers(target): adds the peripheral drivers that build the same on the
#     board and against a register model (mmio.hpp) to `target`.
#   plantar_hw_stm32g474 (m4f build): the board library (drivers + board, clocks, vectors).
#   tests/hw builds the drivers for the host with PLANTAR_G474_MMIO_MODEL.
set(PLANTAR_G474_DIR ${CMAKE_CURRENT_LIST_DIR} CACHE INTERNAL "STM32G474 port sources")
set(PLANTAR_G474_DRIVER_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/src/mmio_bus.cpp ${CMAKE_CURRENT_LIST_DIR}/src/fdcan.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/tim1_pwm.cpp ${CMAKE_CURRENT_LIST_DIR}/src/dual_adc.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/spi_devices.cpp
    CACHE INTERNAL "STM32G474 drivers testable against a register model")

if(PLANTAR_MCU STREQUAL "m4f")
  add_library(plantar_hw_stm32g474 STATIC ${PLANTAR_G474_DRIVER_SOURCES})
  add_library(plantar::hw_stm32g474 ALIAS plantar_hw_stm32g474)
  target_include_directories(plantar_hw_stm32g474 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                         ${CMAKE_CURRENT_SOURCE_DIR}/../include)
  target_link_libraries(plantar_hw_stm32g474 PUBLIC plantar::hw plantar::can_defs)
  plantar_firmware_warnings(plantar_hw_stm32g474)
endif()
