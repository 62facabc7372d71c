# Fault injection (issue 12): the fault layer (hw/sim/fault_injecting_can.hpp), and the faults
# injected into the simulated robot in process (its vcan counterpart: tests/vcan/vcan_faults.cpp).
plantar_add_host_test(NAME fault_injecting_can SOURCES test_fault_injecting_can.cpp
                      LIBS plantar::hw_sim)
