# Warnings are errors in project code. Firmware-subset code (common/, can_defs/, firmware/, hw/
# and every test that compiles it) also gets -Wconversion -Wdouble-promotion.
set(PLANTAR_HOST_WARNINGS -Wall -Wextra -Wpedantic -Werror)
set(PLANTAR_FIRMWARE_WARNINGS ${PLANTAR_HOST_WARNINGS} -Wconversion -Wdouble-promotion)

function(plantar_host_warnings target)
  target_compile_options(${target} PRIVATE ${PLANTAR_HOST_WARNINGS})
endfunction()

function(plantar_firmware_warnings target)
  target_compile_options(${target} PRIVATE ${PLANTAR_FIRMWARE_WARNINGS})
endfunction()
