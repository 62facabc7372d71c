#include "plantar/hw/mcu/semihost.hpp"

#include <cstdint>

namespace plantar::hw::mcu {
namespace {

constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t semihost_call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write(const char* text) {
  semihost_call(kSysWrite0, text);
}

void semihost_exit(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  semihost_call(kSysExitExtended, block);
  for (;;) {
  }
}

}  // namespace plantar::hw::mcu

// newlib's exit() ends here: route it to the emulator so exit(code) sets QEMU's exit code.
extern "C" [[noreturn]] void _exit(int code) {
  plantar::hw::mcu::semihost_exit(code);
}

// assert() without newlib's stdio (which would pull in malloc).
extern "C" [[noreturn]] void __assert_func(const char* file, int line, const char* /*func*/,
                                           const char* expr) {
  (void)line;
  plantar::hw::mcu::semihost_write("assertion failed: ");
  plantar::hw::mcu::semihost_write(expr);
  plantar::hw::mcu::semihost_write(" at ");
  plantar::hw::mcu::semihost_write(file);
  plantar::hw::mcu::semihost_write("\n");
  plantar::hw::mcu::semihost_exit(134);
}
