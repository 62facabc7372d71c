# SocketCAN transport and candump log I/O (Linux host).
add_library(plantar_can STATIC
  src/socketcan.cpp
  src/error_frame.cpp
  src/candump_log.cpp
  src/joint_command.cpp
  src/socketcan_controller.cpp)
add_library(plantar::can ALIAS plantar_can)
target_include_directories(plantar_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_can PUBLIC plantar::can_defs plantar::hw)
target_compile_features(plantar_can PUBLIC cxx_std_20)
if(COMMAND plantar_host_warnings)
  plantar_host_warnings(plantar_can)
else()
  target_compile_options(plantar_can PRIVATE -Wall -Wextra -Wpedantic -Werror)
endif()
