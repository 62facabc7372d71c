# Register-level MCU drivers against host models of their peripherals (issue 28): the STM32G474
# drivers of hw/mcu/stm32g474 compiled for the host with PLANTAR_G474_MMIO_MODEL, every register
# access going to the models here (written from RM0440, not from the drivers). Label unit.
add_library(plantar_g474_models STATIC ${PLANTAR_G474_DRIVER_SOURCES} fdcan_model.cpp
            power_stage_model.cpp flash_model.cpp)
target_compile_definitions(plantar_g474_models PUBLIC PLANTAR_G474_MMIO_MODEL)
target_include_directories(plantar_g474_models PUBLIC ${PLANTAR_G474_DIR}/include
                                                      ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(plantar_g474_models PUBLIC plantar::hw plantar::can_defs plantar::node)
plantar_firmware_warnings(plantar_g474_models)

plantar_add_host_test(NAME g474_fdcan SOURCES test_g474_fdcan.cpp LIBS plantar_g474_models
                      FIRMWARE_WARNINGS)
plantar_add_host_test(NAME g474_power_stage SOURCES test_g474_power_stage.cpp
                      LIBS plantar_g474_models FIRMWARE_WARNINGS)
# The F405 as a classic-CAN variant: its bus layout against the 50 % budget (bus-load tool).
plantar_add_host_test(NAME f405_classic_layout SOURCES test_f405_classic_layout.cpp
                      LIBS plantar::can_defs)
plantar_add_host_test(NAME g474_imu_board SOURCES test_g474_imu_board.cpp LIBS plantar_g474_models
                      FIRMWARE_WARNINGS)
plantar_add_host_test(NAME g474_flash SOURCES test_g474_flash.cpp
                      LIBS plantar_g474_models plantar::boot FIRMWARE_WARNINGS)
# A whole update over FDCAN into the G474 slot: plantar-flash's client, the bootloader node, the
# FDCAN and flash models (label integration: several components together, in process).
plantar_add_host_test(NAME g474_update SOURCES test_g474_update.cpp
                      LIBS plantar_g474_models plantar::boot plantar::flash LABELS integration)
