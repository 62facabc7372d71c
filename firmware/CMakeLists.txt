# Node applications, built for the host (sim port) and for the MCUs from the same sources.
add_subdirectory(motor_driver)
