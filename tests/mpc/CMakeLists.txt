# Impact MPC tests (host).
plantar_add_host_test(NAME impact_mpc SOURCES test_impact_mpc.cpp LIBS plantar::mpc LABELS unit)
plantar_add_host_test(NAME panda_model SOURCES test_panda_model.cpp LIBS plantar::sim LABELS unit)
plantar_add_host_test(NAME contact_bounds SOURCES test_contact_bounds.cpp LIBS plantar::mpc plantar::sim LABELS unit)
plantar_add_host_test(NAME impact_controller SOURCES test_impact_controller.cpp
                      LIBS plantar::mpc plantar::sim LABELS integration)
