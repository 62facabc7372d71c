# Tests of common/. plantar_add_dual_test: host GoogleTest (label unit) + QEMU on both MCUs (label arm).
# plantar_add_host_test: host only.
plantar_add_dual_test(NAME quaternion SOURCES test_quaternion.cpp)
plantar_add_dual_test(NAME kelvin_voigt SOURCES test_kelvin_voigt.cpp)
plantar_add_dual_test(NAME rls SOURCES test_rls.cpp)
plantar_add_dual_test(NAME bezier SOURCES test_bezier.cpp)
plantar_add_dual_test(NAME polynomial SOURCES test_polynomial.cpp)
plantar_add_dual_test(NAME rotations SOURCES test_rotations.cpp)
plantar_add_dual_test(NAME madgwick SOURCES test_madgwick.cpp)
plantar_add_dual_test(NAME motor_math SOURCES test_motor_math.cpp)
plantar_add_dual_test(NAME lipm SOURCES test_lipm.cpp)
plantar_add_dual_test(NAME zmp SOURCES test_zmp.cpp)
plantar_add_dual_test(NAME joint_control SOURCES test_joint_control.cpp)
