# Hardware abstraction: interfaces (include/plantar/hw/) and their ports. The MCU runtime
# (startup, vector table, semihosting, instruction counter) is built in the MCU builds; the sim
# port, backed by sim/, in the host build.
add_library(plantar_hw INTERFACE)
add_library(plantar::hw ALIAS plantar_hw)
target_include_directories(plantar_hw INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(PLANTAR_MCU)
  add_subdirectory(mcu)
endif()
if(PLANTAR_MCU STREQUAL "m4f")
  add_subdirectory(mcu/stm32f405)  # register-level STM32F405 port (motor-driver image)
endif()
add_subdirectory(mcu/stm32g474)  # STM32G474 port: board library (m4f), driver sources (host tests)
if(PLANTAR_MCU STREQUAL "m3")
  add_subdirectory(mcu/lm3s6965)  # register-level LM3S6965 port (IMU-board SPI)
endif()
if(NOT PLANTAR_MCU)
  add_library(plantar_hw_sim STATIC sim/src/sim_motor_board.cpp sim/src/sim_can_bus.cpp
                                  sim/src/sim_flash.cpp
                                  sim/src/sim_spi.cpp sim/src/sim_imu_board.cpp)
  add_library(plantar::hw_sim ALIAS plantar_hw_sim)
  target_include_directories(plantar_hw_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/include)
  target_link_libraries(plantar_hw_sim PUBLIC plantar::hw plantar::sim)
  plantar_host_warnings(plantar_hw_sim)
endif()
