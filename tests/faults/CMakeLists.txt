# Fault injection (issue 12): the fault layer (hw/sim/fault_injecting_can.hpp), and the faults
# injected into the simulated robot in process (its vcan counterpart: tests/vcan/vcan_faults.cpp).
plantar_add_host_test(NAME fault_injecting_can SOURCES test_fault_injecting_can.cpp
                      LIBS plantar::hw_sim)
plantar_add_host_test(NAME faults_in_process SOURCES test_faults_in_process.cpp
                      LIBS plantar::plantard plantar::simnode plantar::imu_board plantar::hw_sim
                      LABELS integration
                      TIMEOUT 120)
if(TARGET test_faults_in_process)
  target_compile_definitions(test_faults_in_process PRIVATE
    PLANTAR_FAULTS_JSON="${CMAKE_BINARY_DIR}/faults_in_process.json"
    PLANTAR_FAULTS_DIR="${CMAKE_CURRENT_BINARY_DIR}/faults_in_process")
endif()
# The boards' sensor-fault options (plantar-sim-motor --fault-encoder-at/--fault-vbus,
# plantar-sim-imu --fault-imu), their vcan run: tests/vcan/vcan_sensor_faults.cpp.
plantar_add_host_test(NAME sensor_fault_options SOURCES test_sensor_fault_options.cpp
                      LIBS plantar::simnode)
if(TARGET test_sensor_fault_options)
  add_dependencies(test_sensor_fault_options plantar-sim-motor plantar-sim-imu)
  target_compile_definitions(test_sensor_fault_options PRIVATE
    PLANTAR_SIM_MOTOR="$<TARGET_FILE:plantar-sim-motor>"
    PLANTAR_SIM_IMU="$<TARGET_FILE:plantar-sim-imu>"
    PLANTAR_FAULT_OPTIONS_DIR="${CMAKE_CURRENT_BINARY_DIR}/sensor_fault_options")
endif()
