# Google Benchmark suites: plantar_add_benchmark(NAME SOURCES)
plantar_add_benchmark(NAME quaternion SOURCES bench_quaternion.cpp LIBS plantar::common)
plantar_add_benchmark(NAME sim_plant SOURCES bench_sim_plant.cpp
                      LIBS plantar::sim plantar::motor_driver plantar::hw_sim plantar::test_support)
plantar_add_benchmark(NAME can SOURCES bench_can.cpp LIBS plantar::can_defs)
plantar_add_benchmark(NAME common_control SOURCES bench_common_control.cpp LIBS plantar::common)
plantar_add_benchmark(NAME motor_driver SOURCES bench_motor_driver.cpp LIBS plantar::motor_driver plantar::hw_sim plantar::test_support)
plantar_add_benchmark(NAME sole SOURCES bench_sole.cpp LIBS plantar::sole)
plantar_add_benchmark(NAME qp SOURCES bench_qp.cpp LIBS plantar::mpc plantar::qp)
plantar_add_benchmark(NAME impact SOURCES bench_impact.cpp
                      LIBS plantar::mpc plantar::sim plantar::test_support)
plantar_add_benchmark(NAME softfoot SOURCES bench_softfoot.cpp LIBS plantar::softfoot plantar::sim)
