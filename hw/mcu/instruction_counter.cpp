#include "plantar/hw/mcu/instruction_counter.hpp"

#include "plantar/hw/mcu/semihost.hpp"

namespace plantar::hw::mcu {
namespace {

struct SysTickRegs {
  std::uint32_t csr;  // control and status
  std::uint32_t rvr;  // reload value
  std::uint32_t cvr;  // current value (counts down)
};

volatile SysTickRegs& systick() {
  return *reinterpret_cast<volatile SysTickRegs*>(0xE000E010u);
}

constexpr std::uint32_t kReload = 0x00FFFFFFu;
constexpr std::uint32_t kEnable = 1u << 0;
constexpr std::uint32_t kTickInt = 1u << 1;
constexpr std::uint32_t kProcessorClock = 1u << 2;

volatile std::uint64_t g_wrapped_ticks = 0;

}  // namespace

void InstructionCounter::start() {
  systick().csr = 0;
  g_wrapped_ticks = 0;
  systick().rvr = kReload;
  systick().cvr = 0;  // any write clears the counter; it reloads on the next tick
  // Select the clock before enabling: QEMU mishandles both changing in one write.
  systick().csr = kProcessorClock;
  systick().csr = kEnable | kTickInt | kProcessorClock;
  // The counter reads 0 until its first reload; ticks() counts from that reload.
  while (systick().cvr == 0u) {
  }
}

std::uint64_t InstructionCounter::ticks() {
  // Re-read when a wrap happened between the two reads.
  for (;;) {
    const std::uint64_t wrapped = g_wrapped_ticks;
    const std::uint32_t current = systick().cvr;
    if (wrapped == g_wrapped_ticks) {
      return wrapped + (kReload - current);
    }
  }
}

std::uint64_t InstructionCounter::instructions() {
  // ns per tick = 1e9 / f; with -icount shift=0 one instruction is one ns.
  return ticks() * 1000000000ull / clock_hz();
}

namespace {

void append_decimal(char*& out, std::uint64_t value) {
  char digits[24];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + static_cast<int>(value % 10u));
    value /= 10u;
  } while (value != 0u);
  while (n > 0) {
    *out++ = digits[--n];
  }
}

void append_text(char*& out, const char* text) {
  while (*text != '\0') {
    *out++ = *text++;
  }
}

}  // namespace

void report_instructions(const char* name, std::uint64_t instructions_per_call) {
  char line[192];
  char* out = line;
  append_text(out, "BENCH {\"name\": \"");
  append_text(out, name);
  append_text(out, "\", \"instructions\": ");
  append_decimal(out, instructions_per_call);
  append_text(out, ", \"target\": \"" PLANTAR_MCU_TARGET_NAME "\"}\n");
  *out = '\0';
  semihost_write(line);
}

void report_value(const char* prefix, const char* name, std::uint64_t value) {
  char line[192];
  char* out = line;
  append_text(out, prefix);
  append_text(out, name);
  append_text(out, " ");
  append_decimal(out, value);
  append_text(out, "\n");
  *out = '\0';
  semihost_write(line);
}

}  // namespace plantar::hw::mcu

extern "C" void plantar_systick_handler() {
  plantar::hw::mcu::g_wrapped_ticks = plantar::hw::mcu::g_wrapped_ticks + 0x01000000u;
}
