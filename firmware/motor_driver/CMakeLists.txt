# The motor driver's control application (no board code: ports live in hw/).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated/include)
set(config_hpp ${generated}/plantar/motor_driver/config_defaults.hpp)
set(hw_toml ${PLANTAR_SOURCE_DIR}/config/joint_m107.toml)
set(node_toml ${PLANTAR_SOURCE_DIR}/config/motor_driver.toml)
add_custom_command(
  OUTPUT ${config_hpp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated}/plantar/motor_driver
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen_config.py ${hw_toml} ${node_toml}
          ${config_hpp}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_config.py ${hw_toml} ${node_toml}
  COMMENT "Generating the motor driver's default parameters from config/"
  VERBATIM)
add_custom_target(plantar_motor_driver_config DEPENDS ${config_hpp})

add_library(plantar_motor_driver STATIC
  src/app.cpp src/current_loop.cpp src/encoder_calibration.cpp src/fault_monitor.cpp src/faults.cpp
  src/impedance.cpp src/joint_loop.cpp
  src/measurements.cpp src/motor_driver.cpp src/parameters.cpp src/state_machine.cpp
  src/can_node.cpp)
add_library(plantar::motor_driver ALIAS plantar_motor_driver)
target_include_directories(plantar_motor_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                       ${generated})
target_link_libraries(plantar_motor_driver PUBLIC plantar::common plantar::hw plantar::node plantar::boot)
add_dependencies(plantar_motor_driver plantar_motor_driver_config)
plantar_firmware_warnings(plantar_motor_driver)
# No fused multiply-add contraction: the M4F image then rounds exactly like the host build, so
# recorded sim data replays in QEMU to 1e-6 (tests/arm/test_motor_driver_replay.cpp); costs ~21
# instructions per current-loop ISR (1456 -> 1477).
target_compile_options(plantar_motor_driver PRIVATE -ffp-contract=off)
# The firmware version the heartbeat reports (and the bootloader's image header will carry).
target_compile_definitions(plantar_motor_driver PUBLIC
                           PLANTAR_FW_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
                           PLANTAR_FW_VERSION_MINOR=${PROJECT_VERSION_MINOR}
                           PLANTAR_FW_VERSION_PATCH=${PROJECT_VERSION_PATCH})
