# Linked as objects (not an archive) so the vector table and reset handler always reach the ELF.
add_library(plantar_mcu_runtime OBJECT startup.cpp semihost.cpp instruction_counter.cpp)
add_library(plantar::mcu_runtime ALIAS plantar_mcu_runtime)
target_include_directories(plantar_mcu_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
plantar_firmware_warnings(plantar_mcu_runtime)
