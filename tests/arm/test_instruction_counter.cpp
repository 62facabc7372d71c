// Calibrates the SysTick instruction counter against a loop of known length: each iteration of
// the asm loop below is exactly 11 instructions (9 nop + subs + bne), so N iterations are
// 11 N instructions (+ a few for entry/exit). The counter must agree within 1 %.
#include <cstdint>

#include "plantar/hw/mcu/instruction_counter.hpp"
#include "plantar/hw/mcu/semihost.hpp"

namespace {

constexpr std::uint32_t kInstructionsPerIteration = 11;

__attribute__((noinline)) void run_known_loop(std::uint32_t iterations) {
  asm volatile(
      "1:\n\t"
      "nop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(iterations)
      :
      : "cc");
}

// Returns true when the measured count is within 1 % of 11 * iterations.
bool calibrate(std::uint32_t iterations, const char* name) {
  plantar::hw::mcu::InstructionCounter::start();
  const std::uint64_t before = plantar::hw::mcu::InstructionCounter::instructions();
  run_known_loop(iterations);
  const std::uint64_t measured = plantar::hw::mcu::InstructionCounter::instructions() - before;
  const std::uint64_t expected = std::uint64_t{kInstructionsPerIteration} * iterations;
  plantar::hw::mcu::report_instructions(name, measured);
  const std::uint64_t error = measured > expected ? measured - expected : expected - measured;
  return error * 100u <= expected;
}

}  // namespace

int main() {
  // 10^4 iterations stay inside one 24-bit SysTick period; 10^7 wrap it several times.
  const bool short_ok = calibrate(10000u, "calibration_loop_1e4_x11");
  const bool long_ok = calibrate(10000000u, "calibration_loop_1e7_x11");
  plantar::hw::mcu::semihost_write(short_ok && long_ok ? "calibration within 1 %\n"
                                                       : "calibration OUT of 1 %\n");
  return short_ok && long_ok ? 0 : 1;
}
