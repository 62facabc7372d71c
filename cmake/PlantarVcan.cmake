# vcan integration tests (label vcan): plantar_add_vcan_test(NAME n COMMAND exe args... [TIMEOUT s]
# [LABELS more...])
# registers a CTest test that runs COMMAND inside a vcan-capable kernel through
# tests/vcan/uml_run.sh: a throwaway network namespace when the running kernel has vcan,
# otherwise User-Mode Linux (DESIGN.md section 4) with vcan0, vcan1 and vcan2 at MTU 72. The test's
# exit code is the result. Targets named in COMMAND may be given as $<TARGET_FILE:...>.
# The tests share one resource lock: they measure timing (latency, throughput) and must not
# compete for the two cores. Set PLANTAR_VCAN_MODE=native|uml in the environment to force one.
include_guard(GLOBAL)

set(PLANTAR_VCAN_RUNNER ${CMAKE_CURRENT_LIST_DIR}/../tests/vcan/uml_run.sh)
set(PLANTAR_VCAN_DEFAULT_TIMEOUT_S 120 CACHE STRING "Timeout of one vcan test, seconds")

function(plantar_add_vcan_test)
  cmake_parse_arguments(V "" "NAME;TIMEOUT" "COMMAND;LABELS" ${ARGN})
  if(PLANTAR_MCU)
    return()
  endif()
  if(NOT V_NAME OR NOT V_COMMAND)
    message(FATAL_ERROR "plantar_add_vcan_test needs NAME and COMMAND")
  endif()
  if(NOT V_TIMEOUT)
    set(V_TIMEOUT ${PLANTAR_VCAN_DEFAULT_TIMEOUT_S})
  endif()
  math(EXPR ctest_timeout "${V_TIMEOUT} + 30")
  add_test(NAME vcan.${V_NAME}
           COMMAND ${PLANTAR_VCAN_RUNNER} --timeout ${V_TIMEOUT} --workdir ${CMAKE_CURRENT_BINARY_DIR}
                   -- ${V_COMMAND}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(vcan.${V_NAME} PROPERTIES LABELS "vcan;${V_LABELS}" TIMEOUT ${ctest_timeout}
                                                 RESOURCE_LOCK plantar_vcan COST 50)
endfunction()
