plantar_add_host_test(NAME sim_pmsm_joint_plant SOURCES test_pmsm_joint_plant.cpp
                      LIBS plantar::sim LABELS unit)
plantar_add_host_test(NAME sim_panda_contact_plant SOURCES test_panda_contact_plant.cpp
                      LIBS plantar::sim LABELS unit)
plantar_add_host_test(NAME sim_softfoot_simulator SOURCES test_softfoot_simulator.cpp
                      LIBS plantar::sim LABELS unit)
plantar_add_host_test(NAME sim_softfoot_imu SOURCES test_softfoot_imu.cpp LIBS plantar::sim
                      LABELS unit)
# The MuJoCo twin (issue 24).
plantar_add_host_test(NAME sim_twin_model SOURCES test_twin_model.cpp LIBS plantar::twin
                      LABELS unit)
plantar_add_host_test(NAME sim_twin_robot SOURCES test_twin_robot.cpp LIBS plantar::twin
                      LABELS unit TIMEOUT 120)
plantar_add_host_test(NAME sim_pmsm_prescribed_motion SOURCES test_pmsm_prescribed_motion.cpp
                      LIBS plantar::sim LABELS unit)
plantar_add_host_test(NAME sim_twin_plantard_config SOURCES test_twin_plantard_config.cpp
                      LIBS plantar::twin plantar::plantard LABELS unit)
target_compile_definitions(test_sim_twin_plantard_config PRIVATE PLANTAR_CONFIG_DIR="${PLANTAR_SOURCE_DIR}/config")
# Issue 26: the joint plant's optional imperfections against closed forms, and their range checks.
plantar_add_host_test(NAME sim_joint_imperfections SOURCES test_joint_imperfections.cpp
                      LIBS plantar::sim LABELS unit)
# Issue 26: the Panda contact plant's mismatch options (laws, object mass, sensor delay).
plantar_add_host_test(NAME sim_panda_contact_mismatch SOURCES test_panda_contact_mismatch.cpp
                      LIBS plantar::sim LABELS unit)
