# Runs SCRIPT with ARGS and checks its exit code and that its output contains EXPECT_OUTPUT.
if(DEPS_FILE)
  set(ENV{PLANTAR_DEPS_FILE} ${DEPS_FILE})
endif()
execute_process(COMMAND bash ${SCRIPT} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message(STATUS "exit ${rc}; stdout: ${out}; stderr: ${err}")
if(NOT rc EQUAL EXPECT_RC)
  message(FATAL_ERROR "expected exit code ${EXPECT_RC}, got ${rc}")
endif()
string(FIND "${out}${err}" "${EXPECT_OUTPUT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "output lacks '${EXPECT_OUTPUT}'")
endif()
