plantar_add_host_test(NAME tsc_clock SOURCES test_tsc_clock.cpp LIBS plantar::tsc_clock
                      LABELS unit)
