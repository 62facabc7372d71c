plantar_add_host_test(NAME motor_driver_closed_loop SOURCES test_closed_loop.cpp
                      LIBS plantar::motor_driver plantar::hw_sim LABELS integration)
