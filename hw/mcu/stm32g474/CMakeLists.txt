# Register-level STM32G474 port (RM0440): FDCAN, TIM1 PWM, dual-ADC injected sampling with
# offset calibration, DRV8323 gate driver, SPI encoders, clocks, IWDG, flash, vectors.
#
#   PLANTAR_G474_DRIVER_SOURCES: the peripheral drivers that build the same on the board and
#     against a register model (mmio.hpp); tests/hw compiles them for the host.
#   plantar_hw_stm32g474 (m4f build): the board library, direct register access.
#   plantar_hw_stm32g474_qemu (m4f build): the same sources with every access going to the
#     QEMU register file (qemu_register_file.hpp): for instruction counts on netduinoplus2 only.
set(PLANTAR_G474_DIR ${CMAKE_CURRENT_LIST_DIR} CACHE INTERNAL "STM32G474 port sources")
set(PLANTAR_G474_DRIVER_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/src/mmio_bus.cpp ${CMAKE_CURRENT_LIST_DIR}/src/fdcan.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/tim1_pwm.cpp ${CMAKE_CURRENT_LIST_DIR}/src/dual_adc.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/spi_devices.cpp ${CMAKE_CURRENT_LIST_DIR}/src/imu_board.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/gpio_nvic.cpp ${CMAKE_CURRENT_LIST_DIR}/src/flash_storage.cpp
    CACHE INTERNAL "STM32G474 drivers testable against a register model")

if(PLANTAR_MCU STREQUAL "m4f")
  set(board_sources ${PLANTAR_G474_DRIVER_SOURCES} src/clock.cpp src/system.cpp src/board.cpp)
  add_library(plantar_hw_stm32g474 STATIC ${board_sources})
  add_library(plantar_hw_stm32g474_qemu STATIC ${board_sources} src/qemu_register_file.cpp)
  target_compile_definitions(plantar_hw_stm32g474_qemu PUBLIC PLANTAR_G474_MMIO_MODEL)
  foreach(lib plantar_hw_stm32g474 plantar_hw_stm32g474_qemu)
    target_include_directories(${lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             ${CMAKE_CURRENT_SOURCE_DIR}/../include)
    target_link_libraries(${lib} PUBLIC plantar::hw plantar::can_defs)
    plantar_firmware_warnings(${lib})
  endforeach()
  add_library(plantar::hw_stm32g474 ALIAS plantar_hw_stm32g474)
  add_library(plantar::hw_stm32g474_qemu ALIAS plantar_hw_stm32g474_qemu)
endif()
