# QP solver tests (host).
plantar_add_host_test(NAME qp_solver SOURCES test_qp_solver.cpp LIBS plantar::qp LABELS unit)
plantar_add_host_test(NAME qp_lexicographic SOURCES test_qp_lexicographic.cpp LIBS plantar::qp
                      LABELS unit)

# The solver sources compiled again with Eigen's run-time allocation check switched on.
plantar_add_host_test(NAME qp_no_alloc SOURCES test_qp_no_alloc.cpp
                      ${PLANTAR_SOURCE_DIR}/host/qp/src/problem.cpp
                      ${PLANTAR_SOURCE_DIR}/host/qp/src/solver.cpp
                      ${PLANTAR_SOURCE_DIR}/host/qp/src/solver_setup.cpp
                      ${PLANTAR_SOURCE_DIR}/host/qp/src/lexicographic.cpp LIBS Eigen3::Eigen LABELS unit)
if(TARGET test_qp_no_alloc)
  target_include_directories(test_qp_no_alloc PRIVATE ${PLANTAR_SOURCE_DIR}/host/qp/include)
  target_compile_options(test_qp_no_alloc PRIVATE
                         -include ${CMAKE_CURRENT_SOURCE_DIR}/eigen_alloc_guard.hpp)
endif()

# The oracle-check regression cases (tests/qp/cases) and the interior-point reference.
plantar_add_host_test(NAME qp_cases SOURCES test_qp_cases.cpp LIBS plantar::qp LABELS unit)
if(TARGET test_qp_cases)
  target_compile_definitions(test_qp_cases PRIVATE
                             PLANTAR_QP_CASES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cases")
endif()
plantar_add_host_test(NAME qp_reference SOURCES test_qp_reference.cpp LIBS plantar::qp LABELS unit)
