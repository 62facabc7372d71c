# SoftFoot posture-to-force estimator (seed 001): IMU quaternions -> sagittal angles -> closed-chain
# refinement -> A(Θ) f = b(Θ) -> contact forces.
find_package(tomlplusplus REQUIRED)
add_library(plantar_softfoot STATIC src/statics.cpp src/estimator.cpp src/imu_frame_can.cpp
                             src/model_config.cpp src/calibration.cpp src/calibration_store.cpp)
add_library(plantar::softfoot ALIAS plantar_softfoot)
target_include_directories(plantar_softfoot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_softfoot PUBLIC plantar::common plantar::can_defs
                      PRIVATE tomlplusplus::tomlplusplus)
plantar_host_warnings(plantar_softfoot)
