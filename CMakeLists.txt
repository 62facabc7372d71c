cmake_minimum_required(VERSION 3.25)
project(plantar VERSION 0.1.0 LANGUAGES C CXX)

# One tree, two kinds of build: the host build (Linux: host/, sim/, host tests, benchmarks; it
# also drives the MCU builds as external projects) and an MCU build (arm-none-eabi toolchain,
# PLANTAR_MCU=m4f|m3: firmware images and the MCU test ELFs).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# No code reads errno after a math call; without this GCC wraps every sqrt in an errno check
# (a branch and a library call on the slow path): ~10 % of a Madgwick update on the host.
add_compile_options(-fno-math-errno)

set(PLANTAR_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(PLANTAR_CMAKE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
list(APPEND CMAKE_MODULE_PATH ${PLANTAR_CMAKE_DIR})
include(PlantarWarnings)
include(PlantarBoards)
include(PlantarTesting)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(PLANTAR_MCU)
  include(PlantarMcu)
else()
  include(PlantarHost)
endif()

add_subdirectory(common)
add_subdirectory(can_defs)
if(NOT PLANTAR_MCU)
  add_subdirectory(sim)
endif()
add_subdirectory(hw)
add_subdirectory(firmware)
if(NOT PLANTAR_MCU)
  include(PlantarVcan)
  add_subdirectory(host)
  add_subdirectory(sim/nodes)
  add_subdirectory(sim/twin)
endif()
add_subdirectory(tests)

if(NOT PLANTAR_MCU)
  plantar_write_manifests()
endif()
