# SoftFoot estimator (host/softfoot) against the quasi-static simulator (sim/).
plantar_add_host_test(NAME softfoot_estimator SOURCES test_softfoot_estimator.cpp
                      LIBS plantar::softfoot plantar::sim LABELS unit)
plantar_add_host_test(NAME softfoot_statics_lu SOURCES test_statics_lu.cpp LIBS plantar::softfoot
                      LABELS unit)
plantar_add_host_test(NAME softfoot_imu_frame_can SOURCES test_imu_frame_can.cpp
                      LIBS plantar::softfoot plantar::sim LABELS unit)
plantar_add_host_test(NAME softfoot_model_config SOURCES test_model_config.cpp
                      LIBS plantar::softfoot plantar::sim LABELS unit)
# Issue 26: the mounting calibration's refusals and store; eq. 1 with W known.
plantar_add_host_test(NAME softfoot_calibration SOURCES test_calibration.cpp
                      LIBS plantar::softfoot plantar::sim LABELS unit)
