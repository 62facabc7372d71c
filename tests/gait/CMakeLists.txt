# Walking stack (issue 10): kinematics, plan, WPG, SRB MPC, controller; the walking body and a
find_package(tomlplusplus REQUIRED)
# closed-loop walk (integration).
set(GAIT_DEFS PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
plantar_add_host_test(NAME gait_kinematics SOURCES test_kinematics.cpp LIBS plantar::gait LABELS unit)
plantar_add_host_test(NAME gait_plan SOURCES test_plan.cpp LIBS plantar::gait LABELS unit)
plantar_add_host_test(NAME gait_wpg SOURCES test_wpg.cpp LIBS plantar::gait plantar::sole LABELS unit)
plantar_add_host_test(NAME gait_mpc SOURCES test_srb_mpc.cpp LIBS plantar::gait LABELS unit)
plantar_add_host_test(NAME gait_walk SOURCES test_walk.cpp LABELS integration TIMEOUT 300
                      LIBS plantar::gait plantar::sim tomlplusplus::tomlplusplus)
target_compile_definitions(test_gait_walk PRIVATE ${GAIT_DEFS})
