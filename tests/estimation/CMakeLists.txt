# Floating-base estimator (issue 25): algebra checks on inputs made with the filter's own
# kinematics; its accuracy is measured on the MuJoCo twin, not here.
plantar_add_host_test(NAME estimation_floating_base SOURCES test_floating_base_kf.cpp
                      LIBS plantar::estimation LABELS unit)
