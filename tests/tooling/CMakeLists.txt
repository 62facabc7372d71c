# The plantar script's contract: bad input exits 2 and names the valid choices; deps --check
# names a missing package and exits 1.
set(script ${PLANTAR_SOURCE_DIR}/plantar)
add_test(NAME unit.plantar_rejects_unknown_preset
         COMMAND ${CMAKE_COMMAND} -DSCRIPT=${script} -DARGS=build\;nonsense -DEXPECT_RC=2
                 "-DEXPECT_OUTPUT=valid: host asan tsan arm-m4f arm-m3"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_command.cmake)
add_test(NAME unit.plantar_rejects_unknown_command
         COMMAND ${CMAKE_COMMAND} -DSCRIPT=${script} -DARGS=frobnicate -DEXPECT_RC=2
                 "-DEXPECT_OUTPUT=valid: deps build test"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_command.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/deps_with_missing.txt
     "cmake\nplantar-no-such-package-xyz   # deliberately absent\n")
add_test(NAME unit.plantar_deps_check_names_missing
         COMMAND ${CMAKE_COMMAND} -DSCRIPT=${script} -DARGS=deps\;--check -DEXPECT_RC=1
                 "-DEXPECT_OUTPUT=missing packages: plantar-no-such-package-xyz"
                 -DDEPS_FILE=${CMAKE_CURRENT_BINARY_DIR}/deps_with_missing.txt
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_command.cmake)
set_tests_properties(unit.plantar_rejects_unknown_preset unit.plantar_rejects_unknown_command
                     unit.plantar_deps_check_names_missing PROPERTIES LABELS unit)
