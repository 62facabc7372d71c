# The walking stack as plantard runs it (issue 25): estimator + walking controller -> impedance
# commands for the drives.
add_library(plantar_locomotion STATIC src/walking_stack.cpp)
add_library(plantar::locomotion ALIAS plantar_locomotion)
target_include_directories(plantar_locomotion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_locomotion PUBLIC plantar::estimation plantar::gait)
target_compile_features(plantar_locomotion PUBLIC cxx_std_20)
plantar_host_warnings(plantar_locomotion)
