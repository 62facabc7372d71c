# Dense convex QP: Goldfarb-Idnani dual active set, lexicographic solve (host only).
add_library(plantar_qp STATIC src/problem.cpp src/solver.cpp src/solver_setup.cpp src/kkt.cpp src/lexicographic.cpp)
add_library(plantar::qp ALIAS plantar_qp)
target_include_directories(plantar_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_qp PUBLIC Eigen3::Eigen)
target_compile_features(plantar_qp PUBLIC cxx_std_20)
plantar_host_warnings(plantar_qp)
