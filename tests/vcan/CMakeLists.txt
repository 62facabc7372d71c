# Programs that run inside the vcan kernel (tests/vcan/uml_run.sh via plantar_add_vcan_test).
# Each prints its checks and figures and exits non-zero on a failed check.
function(plantar_vcan_program name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE plantar::can Threads::Threads)
  if(COMMAND plantar_host_warnings)
    plantar_host_warnings(${name})
  endif()
endfunction()
find_package(Threads REQUIRED)

plantar_vcan_program(vcan_interop)
plantar_add_vcan_test(NAME can_utils_interop COMMAND $<TARGET_FILE:vcan_interop> TIMEOUT 60)
