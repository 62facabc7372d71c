# clock_gettime from the TSC where the kernel's is a system call (User-Mode Linux); see
# include/plantar/clock/tsc_clock.hpp. An OBJECT library: it replaces a C library symbol, so it
# is linked directly into each program that runs in User-Mode Linux (not through a static
# library, whose members the linker would not pull in for the shared libraries' references).
add_library(plantar_tsc_clock OBJECT src/tsc_clock.cpp)
add_library(plantar::tsc_clock ALIAS plantar_tsc_clock)
target_include_directories(plantar_tsc_clock PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(plantar_tsc_clock PUBLIC cxx_std_20)
target_link_libraries(plantar_tsc_clock PUBLIC ${CMAKE_DL_LIBS})
plantar_host_warnings(plantar_tsc_clock)
