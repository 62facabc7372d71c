# SUNDIALS plant models that stand in for the hardware (host build only).
find_package(SUNDIALS REQUIRED)
find_package(tomlplusplus REQUIRED)

add_library(plantar_sim STATIC src/joint_sensors.cpp src/pmsm_joint_params.cpp
                               src/pmsm_joint_plant.cpp src/imu_motion.cpp
                               src/mpu9250_model.cpp src/imu_sensor_params.cpp
                               src/panda_params.cpp src/panda_contact_plant.cpp
                               src/softfoot_params.cpp src/softfoot_simulator.cpp src/softfoot_imu.cpp
                               src/walking_body_plant.cpp)
add_library(plantar::sim ALIAS plantar_sim)
target_include_directories(plantar_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_sim PUBLIC plantar::common
                      PRIVATE SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::kinsol_shared SUNDIALS::nvecserial_shared
                              SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
                              tomlplusplus::tomlplusplus)
target_compile_definitions(plantar_sim PRIVATE PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
plantar_host_warnings(plantar_sim)
