# Tests of common/. plantar_add_dual_test: host GoogleTest (label unit) + QEMU on both MCUs (label arm).
# plantar_add_host_test: host only.
plantar_add_dual_test(NAME quaternion SOURCES test_quaternion.cpp)
