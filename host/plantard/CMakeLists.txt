# plantard, the host daemon: CAN buses <-> supervision, estimators <-> Cyclone DDS.
find_package(tomlplusplus REQUIRED)
add_library(plantar_plantard STATIC src/config.cpp src/supervisor.cpp src/command_gate.cpp
                                    src/recorder.cpp src/log.cpp src/systemd.cpp src/daemon.cpp
                                    src/foot_contact.cpp src/foot_sole.cpp src/walking_mpc.cpp
                                    src/impact_plan.cpp src/locomotion_bridge.cpp)
add_library(plantar::plantard ALIAS plantar_plantard)
target_include_directories(plantar_plantard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_plantard PUBLIC plantar::can plantar::dds plantar::softfoot plantar::sole
                      plantar::gait plantar::mpc plantar::locomotion
                      PRIVATE tomlplusplus::tomlplusplus)
plantar_host_warnings(plantar_plantard)

add_executable(plantard src/main.cpp)
target_link_libraries(plantard PRIVATE plantar::plantard plantar::tsc_clock)
plantar_host_warnings(plantard)
