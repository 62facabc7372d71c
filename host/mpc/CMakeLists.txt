# Impact-aware MPC of seed 002: contact-space bounds, penetration MPC, controller (host only).
add_library(plantar_mpc STATIC src/impact_mpc.cpp src/contact_bounds.cpp src/task_controller.cpp
                               src/impact_controller.cpp)
add_library(plantar::mpc ALIAS plantar_mpc)
target_include_directories(plantar_mpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_mpc PUBLIC plantar::qp plantar::common)
target_compile_features(plantar_mpc PUBLIC cxx_std_20)
plantar_host_warnings(plantar_mpc)
