# Google Benchmark suites: plantar_add_benchmark(NAME SOURCES)
