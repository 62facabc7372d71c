# Node applications, built for the host (sim port) and for the MCUs from the same sources.
add_subdirectory(node)
add_subdirectory(boot)
add_subdirectory(motor_driver)
add_subdirectory(imu_board)
# The STM32F405 motor-driver image (m4f build) and its QEMU smoke test (registered in the host build).
add_subdirectory(motor_driver/mcu)
# The bootloader image (m4f build) and its QEMU checks (host build).
add_subdirectory(boot/mcu)
# The IMU board's STM32G474 images (m4f build) and their checks (host build).
add_subdirectory(imu_board/mcu)
