# The simulated robot's nodes: node firmware (motor driver + bootloader) on the sim port with
# the SUNDIALS plants, reachable over CAN like real boards. Used by tests and the demo; it sits
# above firmware/ and hw/sim, nothing below depends on it.
add_library(plantar_simnode STATIC src/motor_node_runtime.cpp src/robot_harness.cpp
                                   src/sensor_faults.cpp
                                   src/foot_load.cpp src/foot_truth.cpp)
add_library(plantar::simnode ALIAS plantar_simnode)
target_include_directories(plantar_simnode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(plantar_simnode PUBLIC plantar::motor_driver plantar::imu_board plantar::boot
                                             plantar::hw_sim plantar::sim
                                      PRIVATE nlohmann_json::nlohmann_json)
plantar_host_warnings(plantar_simnode)

# One simulated motor driver on a SocketCAN interface, paced to real time.
add_executable(plantar-sim-motor src/sim_motor_main.cpp)
target_link_libraries(plantar-sim-motor PRIVATE plantar::simnode plantar::flash plantar::tsc_clock)
plantar_host_warnings(plantar-sim-motor)

# Simulated IMU boards (13 IMUs each) on SoftFeet under a load profile, on a SocketCAN interface.
add_executable(plantar-sim-imu src/sim_imu_main.cpp)
target_link_libraries(plantar-sim-imu PRIVATE plantar::simnode plantar::can plantar::tsc_clock)
plantar_host_warnings(plantar-sim-imu)

# The simulated robot of a plantard configuration: one node process per configured node.
add_executable(plantar-sim-robot src/sim_robot_main.cpp)
target_link_libraries(plantar-sim-robot PRIVATE plantar::plantard plantar::simnode plantar::tsc_clock)
plantar_host_warnings(plantar-sim-robot)
add_dependencies(plantar-sim-robot plantar-sim-motor plantar-sim-imu)

# ./plantar demo: plantard + the simulated robot + a scripted DDS client (run inside a kernel
# with vcan). Writes out/demo/summary.json and plots.
add_executable(plantar-demo src/demo_main.cpp)
target_link_libraries(plantar-demo PRIVATE plantar::simnode plantar::cli plantar::plantard
                                           plantar::tsc_clock nlohmann_json::nlohmann_json)
plantar_host_warnings(plantar-demo)
add_dependencies(plantar-demo plantard plantar-sim-robot)

# The whole robot on the MuJoCo twin on vcan, in real time or in lock-step with plantard.
add_executable(plantar-sim-twin src/sim_twin_main.cpp)
target_link_libraries(plantar-sim-twin PRIVATE plantar::plantard plantar::twin plantar::can plantar::simnode
                      plantar::tsc_clock)
plantar_host_warnings(plantar-sim-twin)
