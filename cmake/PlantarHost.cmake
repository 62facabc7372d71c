# Host build settings: GoogleTest, Google Benchmark, and the MCU builds as external projects so
# that one `ctest` runs host and QEMU tests together.
include(ExternalProject)
enable_testing()
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

option(PLANTAR_MCU_TESTS "Build the MCU targets and run their tests in QEMU" ON)
set(PLANTAR_MCU_BINARY_ROOT ${CMAKE_BINARY_DIR}/mcu)
set(PLANTAR_QEMU_RUNNER ${PLANTAR_CMAKE_DIR}/run_qemu.sh)

if(PLANTAR_MCU_TESTS)
  find_program(PLANTAR_ARM_GXX arm-none-eabi-g++)
  find_program(PLANTAR_ARM_NM arm-none-eabi-nm)
  find_program(PLANTAR_ARM_SIZE arm-none-eabi-size)
  find_program(PLANTAR_QEMU qemu-system-arm)
  if(NOT PLANTAR_ARM_GXX OR NOT PLANTAR_ARM_NM OR NOT PLANTAR_QEMU)
    message(FATAL_ERROR "PLANTAR_MCU_TESTS needs arm-none-eabi-g++ and qemu-system-arm "
                        "(run ./plantar deps), or configure with -DPLANTAR_MCU_TESTS=OFF")
  endif()
  foreach(kind ${PLANTAR_MCU_KINDS})
    ExternalProject_Add(mcu_${kind}
      SOURCE_DIR ${PLANTAR_SOURCE_DIR}
      BINARY_DIR ${PLANTAR_MCU_BINARY_ROOT}/${kind}
      CMAKE_GENERATOR ${CMAKE_GENERATOR}
      CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PLANTAR_CMAKE_DIR}/toolchains/arm-none-eabi.cmake
                 -DPLANTAR_MCU=${kind} -DCMAKE_BUILD_TYPE=Release
      BUILD_ALWAYS ON
      INSTALL_COMMAND ""
      USES_TERMINAL_BUILD ON)
  endforeach()
endif()
