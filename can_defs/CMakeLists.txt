# CAN protocol: plantar.dbc is the source of truth; gen_codec.py turns it into the header-only
# constexpr codec plantar/can/messages.hpp in the build tree. Used by the host build and the
# arm-none-eabi builds alike (python3 runs on the build machine in both).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(PLANTAR_CAN_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated/include)
set(PLANTAR_CAN_MESSAGES_HPP ${PLANTAR_CAN_GENERATED_INCLUDE}/plantar/can/messages.hpp)
set(PLANTAR_CAN_DBC ${CMAKE_CURRENT_SOURCE_DIR}/plantar.dbc CACHE INTERNAL "The protocol's DBC")

add_custom_command(
  OUTPUT ${PLANTAR_CAN_MESSAGES_HPP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PLANTAR_CAN_GENERATED_INCLUDE}/plantar/can
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py ${PLANTAR_CAN_DBC}
          ${PLANTAR_CAN_MESSAGES_HPP}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py ${PLANTAR_CAN_DBC}
  COMMENT "Generating the CAN codec from plantar.dbc"
  VERBATIM)
add_custom_target(plantar_can_codec_gen DEPENDS ${PLANTAR_CAN_MESSAGES_HPP})

add_library(plantar_can_defs INTERFACE)
add_library(plantar::can_defs ALIAS plantar_can_defs)
target_include_directories(plantar_can_defs INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${PLANTAR_CAN_GENERATED_INCLUDE})
target_compile_features(plantar_can_defs INTERFACE cxx_std_20)
add_dependencies(plantar_can_defs plantar_can_codec_gen)

# Compiles every header once with the firmware warning set (and, in the MCU builds, with the
# arm-none-eabi flags); its static_asserts evaluate the codec at compile time.
add_library(plantar_can_defs_selfcheck OBJECT selfcheck.cpp)
target_link_libraries(plantar_can_defs_selfcheck PRIVATE plantar::can_defs)
if(COMMAND plantar_firmware_warnings)
  plantar_firmware_warnings(plantar_can_defs_selfcheck)
else()
  target_compile_options(plantar_can_defs_selfcheck PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Werror)
endif()
