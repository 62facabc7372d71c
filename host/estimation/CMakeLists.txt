# Floating-base state estimation (issue 25): trunk IMU + leg kinematics + contact.
add_library(plantar_estimation STATIC src/floating_base_kf.cpp)
add_library(plantar::estimation ALIAS plantar_estimation)
target_include_directories(plantar_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_estimation PUBLIC plantar::common)
target_compile_features(plantar_estimation PUBLIC cxx_std_20)
plantar_host_warnings(plantar_estimation)
