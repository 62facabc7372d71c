# DDS clients of plantard: the RobotClient library and plantar-cli (for people on the robot).
add_library(plantar_cli STATIC src/robot_client.cpp)
add_library(plantar::cli ALIAS plantar_cli)
target_include_directories(plantar_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_cli PUBLIC plantar::dds)
plantar_host_warnings(plantar_cli)

add_executable(plantar-cli src/plantar_cli_main.cpp)
target_link_libraries(plantar-cli PRIVATE plantar::cli plantar::tsc_clock)
plantar_host_warnings(plantar-cli)
