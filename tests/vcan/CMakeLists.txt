# Programs that run inside the vcan kernel (tests/vcan/uml_run.sh via plantar_add_vcan_test).
# Each prints its checks and figures and exits non-zero on a failed check.
function(plantar_vcan_program name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE plantar::can plantar::tsc_clock Threads::Threads)
  if(COMMAND plantar_host_warnings)
    plantar_host_warnings(${name})
  endif()
endfunction()
find_package(Threads REQUIRED)

plantar_vcan_program(vcan_interop)
plantar_add_vcan_test(NAME can_utils_interop COMMAND $<TARGET_FILE:vcan_interop> TIMEOUT 60)

plantar_vcan_program(vcan_e2e)
plantar_add_vcan_test(NAME e2e_injected_faults COMMAND $<TARGET_FILE:vcan_e2e> TIMEOUT 60)

plantar_vcan_program(vcan_link)
plantar_add_vcan_test(NAME link_down_up COMMAND $<TARGET_FILE:vcan_link> TIMEOUT 60)

plantar_vcan_program(vcan_throughput)
plantar_add_vcan_test(NAME throughput_10k_fps
  COMMAND $<TARGET_FILE:vcan_throughput> ${CMAKE_BINARY_DIR}/can_vcan_throughput.log
          ${CMAKE_BINARY_DIR}/can_vcan_throughput.json 10
  TIMEOUT 90)

# The TSC clock (host/clock) inside User-Mode Linux, where it is on by default: each of its reads
# must fall between two kernel reads around it (the process itself keeps the kernel's clock).
plantar_add_vcan_test(NAME tsc_clock
  COMMAND /usr/bin/env PLANTAR_TSC_CLOCK=0 $<TARGET_FILE:test_tsc_clock>
          --gtest_filter=TscClockOnThisMachine.* TIMEOUT 60)

plantar_vcan_program(vcan_latency)
plantar_add_vcan_test(NAME latency_1khz
  COMMAND $<TARGET_FILE:vcan_latency> ${CMAKE_BINARY_DIR}/can_vcan_latency.json 3000 TIMEOUT 60)

# Firmware update over vcan (issue 13): the simulated motor driver and plantar-flash as processes.
plantar_add_vcan_test(NAME firmware_update
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_flash.sh $<TARGET_FILE:plantar-sim-motor>
          $<TARGET_FILE:plantar-flash> $<TARGET_FILE:plantar-mkimage>
          ${CMAKE_BINARY_DIR}/flash_vcan_throughput.json
  TIMEOUT 240)

# An independent subscriber from the IDL alone: its own idlc run over the IDL files, C, and the
# Cyclone DDS C API - no plantar library (issue 11).
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET idl_subscriber_types
              FILES ${PLANTAR_SOURCE_DIR}/host/dds/idl/ros2_types.idl
                    ${PLANTAR_SOURCE_DIR}/host/dds/idl/plantar_types.idl
              DEFAULT_EXTENSIBILITY final
              INCLUDES ${PLANTAR_SOURCE_DIR}/host/dds/idl)
add_executable(idl_subscriber idl_subscriber.c)
target_link_libraries(idl_subscriber PRIVATE idl_subscriber_types CycloneDDS::ddsc)

# plantard end to end (issue 11): the simulated robot, the daemon and a DDS client on loopback.
add_executable(vcan_daemon vcan_daemon.cpp)
target_link_libraries(vcan_daemon PRIVATE plantar::plantard plantar::cli plantar::simnode plantar::tsc_clock)
plantar_host_warnings(vcan_daemon)
add_dependencies(vcan_daemon plantard plantar-sim-motor plantar-sim-imu idl_subscriber)
# Two boards per leg bus: User-Mode Linux, where vcan lives on this machine, has one CPU at
# ~70 us per system call, and eight boards at nominal rates overload it (tests/vcan/README.md).
#   tests/vcan/uml_run.sh -- build/host/tests/vcan/vcan_daemon build/host . out/daemon.json [N]
plantar_add_vcan_test(NAME daemon_end_to_end
  COMMAND $<TARGET_FILE:vcan_daemon> ${CMAKE_BINARY_DIR} ${PLANTAR_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/plantard_vcan_end_to_end.json 2
  TIMEOUT 240 LABELS dds)

# The README's main job, shortened (./plantar demo runs the same program) and on one board per
# bus (a motor driver per leg, the left foot's IMU board): in CI other tests share the machine
# with User-Mode Linux, and the whole demo robot is at the limit of its one CPU.
plantar_add_vcan_test(NAME demo
  COMMAND $<TARGET_FILE:plantar-demo> --build ${CMAKE_BINARY_DIR} --source ${PLANTAR_SOURCE_DIR}
          --out ${CMAKE_BINARY_DIR}/demo_test --move-s 3 --per-bus 1
  TIMEOUT 180 LABELS dds)

# Fault injection through the real daemon (issue 12): link faults per board (plantar-sim-motor
# --fault-*), bus-off, reboot, daemon killed and restarted; a raw-socket sniffer against the
# daemon's logs. Its in-process counterpart: tests/faults.
add_executable(vcan_faults vcan_faults.cpp)
target_link_libraries(vcan_faults PRIVATE plantar::plantard plantar::cli plantar::simnode plantar::tsc_clock)
plantar_host_warnings(vcan_faults)
add_dependencies(vcan_faults plantard plantar-sim-motor)
plantar_add_vcan_test(NAME faults
  COMMAND $<TARGET_FILE:vcan_faults> ${CMAKE_BINARY_DIR} ${PLANTAR_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/vcan_faults.json
  TIMEOUT 180 LABELS dds)

# Soak (issue 12): the demo's robot and plantard at nominal rates; ./plantar soak --minutes M runs
# the long one (out/soak/summary.json), CTest one of 45 s after a 10 s warm-up.
add_executable(vcan_soak vcan_soak.cpp)
target_link_libraries(vcan_soak PRIVATE plantar::plantard plantar::cli plantar::simnode plantar::tsc_clock)
plantar_host_warnings(vcan_soak)
add_dependencies(vcan_soak plantard plantar-sim-robot plantar-sim-motor)
plantar_add_vcan_test(NAME soak_short
  COMMAND $<TARGET_FILE:vcan_soak> ${CMAKE_BINARY_DIR} ${PLANTAR_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/soak_short 20 10
  TIMEOUT 150 LABELS dds)

# Sensor faults through the real daemon (issue 12): encoder failure, bus-voltage sag, IMU absent
# and stuck (plantar-sim-motor --fault-encoder-at / --fault-vbus, plantar-sim-imu --fault-imu);
# the raw-socket sniffer against the daemon's log. In process: tests/faults.
add_executable(vcan_sensor_faults vcan_sensor_faults.cpp)
target_link_libraries(vcan_sensor_faults PRIVATE plantar::plantard plantar::cli plantar::simnode
                                                 plantar::tsc_clock)
plantar_host_warnings(vcan_sensor_faults)
add_dependencies(vcan_sensor_faults plantard plantar-sim-motor plantar-sim-imu)
plantar_add_vcan_test(NAME sensor_faults
  COMMAND $<TARGET_FILE:vcan_sensor_faults> ${CMAKE_BINARY_DIR} ${PLANTAR_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/vcan_sensor_faults.json
  TIMEOUT 120 LABELS dds)
# Alone on the machine: its bounds are in board and daemon ticks, but a second core busy with
# other tests' builds and runs stalls User-Mode Linux past the boot and command timeouts.
set_tests_properties(vcan.sensor_faults PROPERTIES RUN_SERIAL TRUE)

# The whole robot on the MuJoCo twin in lock-step through plantard, twice: identical CAN logs
# (issue 24 item 4). 3 s of simulated time each (the stand, then the first steps).
plantar_add_vcan_test(NAME twin_lockstep_determinism
  COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/twin_lockstep_determinism.sh ${CMAKE_BINARY_DIR}
          ${PLANTAR_SOURCE_DIR} ${CMAKE_BINARY_DIR}/out/twin_lockstep 3
  TIMEOUT 300)
