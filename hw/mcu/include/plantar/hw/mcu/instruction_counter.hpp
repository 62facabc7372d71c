// Instruction counting on QEMU Cortex-M boards from SysTick.
//
// Run QEMU with `-icount shift=0`: every instruction advances virtual time by exactly 1 ns, and
// SysTick counts at the processor clock, so instructions = ticks * (1e9 / f_clock_Hz). SysTick
// is 24 bits wide; its wrap interrupt extends it to 64 bits. The count is exact only on average
// (one tick is ~6 instructions at 168 MHz): measure many calls and divide.
#pragma once

#include <cstdint>

namespace plantar::hw::mcu {

class InstructionCounter {
 public:
  // Starts SysTick from its reload value with the wrap interrupt enabled.
  static void start();
  // SysTick ticks since start().
  static std::uint64_t ticks();
  // Instructions since start(), from ticks and the board's clock (PLANTAR_MCU_CLOCK_HZ).
  static std::uint64_t instructions();
  static constexpr std::uint64_t clock_hz() { return PLANTAR_MCU_CLOCK_HZ; }
};

// Prints `{"name": ..., "instructions": N, "target": ...}` on one line prefixed by "BENCH ",
// the record `./plantar bench` collects into out/bench/.
void report_instructions(const char* name, std::uint64_t instructions_per_call);
// Prints `<prefix><name> <value>` on one line (a figure that is not an instruction count).
void report_value(const char* prefix, const char* name, std::uint64_t value);

// Calls fn(i) for i = 0 .. calls - 1 and reports the mean instructions per call (the loop's own
// few instructions included).
template <typename Fn>
void measure_instructions(const char* name, std::uint32_t calls, Fn&& fn) {
  InstructionCounter::start();
  const std::uint64_t before = InstructionCounter::instructions();
  for (std::uint32_t i = 0; i < calls; ++i) {
    fn(i);
  }
  const std::uint64_t total = InstructionCounter::instructions() - before;
  report_instructions(name, total / calls);
}

}  // namespace plantar::hw::mcu
