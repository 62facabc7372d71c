# Test registration shared by the host build and the MCU builds.
#
# The same tests/ CMakeLists are read by both builds:
#  - in the host build, plantar_add_dual_test makes a GoogleTest executable (label unit) and
#    registers one QEMU run per MCU (label arm) of the ELF that the MCU build makes;
#  - in an MCU build (PLANTAR_MCU set), it makes that ELF. Host-only functions do nothing there.
# Every MCU ELF also gets a test that its symbols hold no heap (label arm).
include_guard(GLOBAL)

set(PLANTAR_QEMU_TIMEOUT_S 120 CACHE STRING "Timeout of one QEMU test run, seconds")

# ---- host ---------------------------------------------------------------------------------
function(plantar_add_host_test)
  cmake_parse_arguments(T "FIRMWARE_WARNINGS" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(PLANTAR_MCU)
    return()
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  add_executable(test_${T_NAME} ${T_SOURCES})
  target_link_libraries(test_${T_NAME} PRIVATE plantar::test_support GTest::gtest_main ${T_LIBS})
  if(T_FIRMWARE_WARNINGS)
    plantar_firmware_warnings(test_${T_NAME})
  else()
    plantar_host_warnings(test_${T_NAME})
  endif()
  list(GET T_LABELS 0 first_label)
  add_test(NAME ${first_label}.${T_NAME} COMMAND test_${T_NAME})
  set_tests_properties(${first_label}.${T_NAME} PROPERTIES LABELS "${T_LABELS}")
  if(T_TIMEOUT)
    set_tests_properties(${first_label}.${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

function(plantar_add_benchmark)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  if(PLANTAR_MCU)
    return()
  endif()
  # Not in `all`: ./plantar bench builds them (target `benchmarks`); the test run does not need
  # them, and CI's 30 minutes do not have the ~2 minutes they take to compile.
  add_executable(bench_${B_NAME} EXCLUDE_FROM_ALL ${B_SOURCES})
  target_link_libraries(bench_${B_NAME} PRIVATE benchmark::benchmark_main ${B_LIBS})
  plantar_host_warnings(bench_${B_NAME})
  set_property(GLOBAL APPEND PROPERTY PLANTAR_BENCHMARKS bench_${B_NAME})
endfunction()

# An experiment program (recomputes a paper's result): `./plantar experiment NAME` runs it with
# --out out/NAME; CTest runs it too (label experiment) into the build tree.
function(plantar_add_experiment)
  cmake_parse_arguments(E "" "NAME;TIMEOUT" "SOURCES;LIBS;ARGS" ${ARGN})
  if(PLANTAR_MCU)
    return()
  endif()
  add_executable(experiment_${E_NAME} ${E_SOURCES})
  target_link_libraries(experiment_${E_NAME} PRIVATE ${E_LIBS})
  plantar_host_warnings(experiment_${E_NAME})
  set_property(GLOBAL APPEND PROPERTY PLANTAR_EXPERIMENTS ${E_NAME})
  add_test(NAME experiment.${E_NAME}
           COMMAND experiment_${E_NAME} --out ${CMAKE_BINARY_DIR}/out/${E_NAME} ${E_ARGS})
  set_tests_properties(experiment.${E_NAME} PROPERTIES LABELS experiment)
  if(E_TIMEOUT)
    set_tests_properties(experiment.${E_NAME} PROPERTIES TIMEOUT ${E_TIMEOUT})
  endif()
endfunction()

# Lists the benchmark and experiment executables for the plantar script (host build only).
function(plantar_write_manifests)
  get_property(benches GLOBAL PROPERTY PLANTAR_BENCHMARKS)
  set(bench_lines "")
  foreach(b ${benches})
    string(APPEND bench_lines "$<TARGET_FILE:${b}>\n")
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/benchmarks.txt CONTENT "${bench_lines}")
  if(benches)
    add_custom_target(benchmarks DEPENDS ${benches})
  endif()
  get_property(experiments GLOBAL PROPERTY PLANTAR_EXPERIMENTS)
  set(experiment_lines "")
  foreach(e ${experiments})
    string(APPEND experiment_lines "${e} $<TARGET_FILE:experiment_${e}>\n")
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/experiments.txt CONTENT "${experiment_lines}")
endfunction()

# ---- MCU ELF construction (MCU build) -------------------------------------------------------
function(_plantar_mcu_executable name)
  add_executable(${name} ${ARGN})
  if(PLANTAR_IMAGE_LINKER_SCRIPT)
    set(script ${PLANTAR_IMAGE_LINKER_SCRIPT})
  else()
    set(script ${PLANTAR_MCU_LINKER_SCRIPT})
  endif()
  target_link_options(${name} PRIVATE -T${script})
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${script})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf"
                                           RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(${name} PRIVATE plantar::mcu_runtime)
  plantar_firmware_warnings(${name})
  add_custom_command(TARGET ${name} POST_BUILD
                     COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}>
                     VERBATIM)
endfunction()

# ---- host side of MCU tests: one QEMU run per MCU -----------------------------------------
# elf_name: the ELF's base name; machine_var: qemu_machine (tests) or count_machine (SysTick
# instruction counting); extra arguments: test properties (e.g. WILL_FAIL TRUE).
function(_plantar_register_qemu_runs elf_name test_name labels machine_var)
  if(PLANTAR_MCU OR NOT PLANTAR_MCU_TESTS)
    return()
  endif()
  foreach(kind ${PLANTAR_MCU_KINDS})
    plantar_board_info(${kind})
    set(elf ${PLANTAR_MCU_BINARY_ROOT}/${kind}/bin/${elf_name}.elf)
    set(name arm.${kind}.${test_name})
    add_test(NAME ${name}
             COMMAND ${PLANTAR_QEMU_RUNNER} ${PLANTAR_BOARD_${machine_var}} ${elf})
    set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${PLANTAR_QEMU_TIMEOUT_S}
                                            ${ARGN})
    if(NOT "bench" IN_LIST labels)
      add_test(NAME arm.${kind}.noheap.${elf_name}
               COMMAND ${CMAKE_COMMAND} -DNM=${PLANTAR_ARM_NM} -DSIZE=${PLANTAR_ARM_SIZE}
                       -DELF=${elf} -P ${PLANTAR_CMAKE_DIR}/check_no_heap.cmake)
      set_tests_properties(arm.${kind}.noheap.${elf_name} PROPERTIES LABELS arm)
    endif()
  endforeach()
endfunction()

# A test source written with tests/support/plantar_test.hpp: GoogleTest on the host, and the
# same file on every MCU under QEMU.
function(plantar_add_dual_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;MCU_LIBS" ${ARGN})
  if(PLANTAR_MCU)
    _plantar_mcu_executable(${T_NAME} ${T_SOURCES} ${PLANTAR_SOURCE_DIR}/tests/support/mcu_test_main.cpp)
    target_link_libraries(${T_NAME} PRIVATE plantar::test_support ${T_LIBS} ${T_MCU_LIBS})
    return()
  endif()
  plantar_add_host_test(NAME ${T_NAME} SOURCES ${T_SOURCES} LIBS ${T_LIBS} LABELS unit
                        FIRMWARE_WARNINGS)
  _plantar_register_qemu_runs(${T_NAME} ${T_NAME} arm qemu_machine)
endfunction()

# A program for the MCU only, with its own main(); its return value is the test result.
#   WILL_FAIL: the test passes when the program fails (proves failures propagate).
#   ON_COUNT_MACHINE: run on the board's instruction-counting machine (see PlantarBoards.cmake).
#   KINDS: only these MCUs (a chip-specific port's test); default all of PLANTAR_MCU_KINDS.
function(plantar_add_arm_test)
  cmake_parse_arguments(T "WILL_FAIL;ON_COUNT_MACHINE" "NAME" "SOURCES;LIBS;KINDS" ${ARGN})
  if(T_KINDS)
    set(PLANTAR_MCU_KINDS ${T_KINDS})  # this function's scope: _plantar_register_qemu_runs sees it
    if(PLANTAR_MCU AND NOT PLANTAR_MCU IN_LIST T_KINDS)
      return()
    endif()
  endif()
  if(PLANTAR_MCU)
    _plantar_mcu_executable(${T_NAME} ${T_SOURCES})
    target_link_libraries(${T_NAME} PRIVATE ${T_LIBS})
    return()
  endif()
  set(machine qemu_machine)
  if(T_ON_COUNT_MACHINE)
    set(machine count_machine)
  endif()
  set(props)
  if(T_WILL_FAIL)
    set(props WILL_FAIL TRUE)
  endif()
  _plantar_register_qemu_runs(${T_NAME} ${T_NAME} arm ${machine} ${props})
endfunction()

# An MCU benchmark: prints "BENCH {json}" records that `./plantar bench` collects. Run on each
# board's counting machine with -icount shift=0 (label bench, not part of `./plantar test`).
function(plantar_add_arm_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  if(PLANTAR_MCU)
    _plantar_mcu_executable(${B_NAME} ${B_SOURCES})
    target_link_libraries(${B_NAME} PRIVATE ${B_LIBS})
    return()
  endif()
  if(NOT PLANTAR_MCU_TESTS)
    return()
  endif()
  foreach(kind ${PLANTAR_MCU_KINDS})
    plantar_board_info(${kind})
    set(name armbench.${kind}.${B_NAME})
    add_test(NAME ${name} COMMAND ${PLANTAR_QEMU_RUNNER} ${PLANTAR_BOARD_count_machine}
                                  ${PLANTAR_MCU_BINARY_ROOT}/${kind}/bin/${B_NAME}.elf)
    set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT 600)
  endforeach()
endfunction()

# A host program that records sim data for a QEMU replay test: built from SOURCES, run as
# `NAME OUTPUT.hpp` to write ${PLANTAR_MCU_BINARY_ROOT}/replay/OUTPUT before the MCU builds start
# (they include it), and run once more as the host test integration.TEST (its self-check).
# DEPENDS: the config files the recording depends on.
function(plantar_add_replay_recorder)
  cmake_parse_arguments(R "" "NAME;OUTPUT;TEST;COMMENT" "SOURCES;LIBS;DEPENDS" ${ARGN})
  if(PLANTAR_MCU)
    return()
  endif()
  add_executable(${R_NAME} ${R_SOURCES})
  target_link_libraries(${R_NAME} PRIVATE plantar::test_support ${R_LIBS})
  plantar_host_warnings(${R_NAME})
  set(out ${PLANTAR_MCU_BINARY_ROOT}/replay/${R_OUTPUT})
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PLANTAR_MCU_BINARY_ROOT}/replay
    COMMAND ${R_NAME} ${out}
    DEPENDS ${R_NAME} ${R_DEPENDS}
    COMMENT "${R_COMMENT}"
    VERBATIM)
  add_custom_target(${R_NAME}_output ALL DEPENDS ${out})
  foreach(kind ${PLANTAR_MCU_KINDS})
    if(TARGET mcu_${kind})
      add_dependencies(mcu_${kind} ${R_NAME}_output)
    endif()
  endforeach()
  add_test(NAME integration.${R_TEST} COMMAND ${R_NAME} ${CMAKE_CURRENT_BINARY_DIR}/check_${R_OUTPUT})
  set_tests_properties(integration.${R_TEST} PROPERTIES LABELS integration)
endfunction()

# The MCU side of a replay: a QEMU test and a QEMU benchmark that include the recorded header
# DATA (from plantar_add_replay_recorder). An MCU build without the header (a standalone one)
# skips both.
function(plantar_add_replay_arm_targets)
  cmake_parse_arguments(R "" "DATA;TEST;TEST_SOURCE;BENCH;BENCH_SOURCE" "LIBS" ${ARGN})
  if(NOT PLANTAR_MCU)
    plantar_add_arm_test(NAME ${R_TEST} SOURCES ${R_TEST_SOURCE})
    plantar_add_arm_bench(NAME ${R_BENCH} SOURCES ${R_BENCH_SOURCE})
    return()
  endif()
  get_filename_component(dir ${CMAKE_BINARY_DIR}/../replay ABSOLUTE)
  if(NOT EXISTS ${dir}/${R_DATA})
    message(STATUS "No ${dir}/${R_DATA} (made by the host build): ${R_TEST} and ${R_BENCH} "
                   "are not built")
    return()
  endif()
  plantar_add_arm_test(NAME ${R_TEST} SOURCES ${R_TEST_SOURCE} LIBS ${R_LIBS} plantar::test_support)
  target_include_directories(${R_TEST} PRIVATE ${dir})
  plantar_add_arm_bench(NAME ${R_BENCH} SOURCES ${R_BENCH_SOURCE} LIBS ${R_LIBS} plantar::test_support)
  target_include_directories(${R_BENCH} PRIVATE ${dir})
endfunction()
