// ARM semihosting (bkpt 0xAB) for console output and exit codes under QEMU or a debug probe.
// Only for test and bring-up images: on a board without a debugger attached, bkpt faults.
#pragma once

#include <cstddef>

namespace plantar::hw::mcu {

// Writes a NUL-terminated string to the host's stdout (SYS_WRITE0).
void semihost_write(const char* text);

// Ends the emulation with this exit code (SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit).
[[noreturn]] void semihost_exit(int code);

}  // namespace plantar::hw::mcu
