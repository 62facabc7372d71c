# Walking stack of seed 003 (kinematics, gait plan, VMC, SRB MPC, swing PD) and seed 000's
# walking pattern generator (host only).
add_library(plantar_gait STATIC src/plan.cpp src/srb_mpc.cpp src/srb_riccati.cpp src/srb_mpc_riccati.cpp src/vmc.cpp src/controller.cpp
                                src/wpg.cpp src/config.cpp)
add_library(plantar::gait ALIAS plantar_gait)
target_include_directories(plantar_gait PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(tomlplusplus REQUIRED)
target_link_libraries(plantar_gait PUBLIC plantar::qp plantar::common PRIVATE tomlplusplus::tomlplusplus)
target_compile_features(plantar_gait PUBLIC cxx_std_20)
plantar_host_warnings(plantar_gait)
