// The kernel's clocks read from the CPU's time-stamp counter, for kernels whose clock_gettime is
// a system call (User-Mode Linux: 73 us a read, DESIGN.md §4 and tests/vcan/README.md).
//
// Natively clock_gettime costs ~20 ns: the vDSO reads the TSC in user space and scales it with
// the kernel's calibration. User-Mode Linux maps a vDSO whose clock_gettime is a system call, so
// every clock read - Cyclone DDS reads CLOCK_MONOTONIC once per sample written - costs as much as
// a CAN frame's whole handling. TscClock does what the vDSO does natively: it anchors each clock
// to the TSC with bracketed kernel reads (TSC, clock_gettime, TSC; the narrowest of a few), scales
// the TSC by the frequency measured against the kernel since the first anchor, and re-anchors
// every `anchor_period_ns`. Guarantees:
//  * until the frequency is measured over `min_baseline_ns`, and whenever the TSC is further than
//    2 anchor periods from the last anchor (a stall, or the TSC jumped: a VM moved), a read is
//    the kernel's own (a system call): no extrapolation beyond that;
//  * CLOCK_MONOTONIC and CLOCK_BOOTTIME never go back, across threads;
//  * every clock other than REALTIME, MONOTONIC(_RAW, _COARSE) and BOOTTIME is the kernel's.
//
// The interposer (tsc_clock.cpp) defines clock_gettime for the whole process - libstdc++'s
// std::chrono and Cyclone DDS included - and turns the TSC on only when the kernel's read costs
// more than 1 us and the CPU has an invariant TSC; PLANTAR_TSC_CLOCK=0 turns it off, =1 on.
#pragma once

#include <time.h>

#include <array>
#include <atomic>
#include <cstdint>

namespace plantar::clock {

struct TscClockOptions {
  std::int64_t anchor_period_ns = 100'000'000;  // re-anchor every 100 ms
  std::int64_t min_baseline_ns = 500'000'000;   // the frequency is measured over at least this
  int bracket_tries = 3;                        // kernel reads per anchor, the narrowest kept
};

class TscClock {
 public:
  using TickSource = std::uint64_t (*)();
  using KernelClock = int (*)(clockid_t, timespec*);

  // `ticks`: the counter (rdtsc in production, a fake in tests); `kernel`: the kernel's reads.
  TscClock(TickSource ticks, KernelClock kernel, TscClockOptions options = {});

  // clock_gettime's contract: 0 and *ts set, or -1 with errno set (by the kernel read).
  int read(clockid_t id, timespec* ts);

  // The calibration in force, for logs and tests.
  bool calibrated() const;
  double ns_per_tick() const;
  // Half the width of the last MONOTONIC anchor's bracket: the anchor's uncertainty [ns].
  std::int64_t anchor_uncertainty_ns() const;

 private:
  static constexpr std::size_t kClocks = 3;  // realtime, monotonic, boottime
  struct Calibration {
    std::array<std::uint64_t, kClocks> tick{};  // each clock's anchor, on the counter
    std::array<std::int64_t, kClocks> ns{};     // ... and the clock's value there
    double ns_per_tick = 0.0;                   // 0: not yet measured
    std::uint64_t stale_after_ticks = 0;        // re-anchor once the counter passes tick + this
    std::uint64_t refuse_after_ticks = 0;       // beyond this, no extrapolation
    std::int64_t uncertainty_ns = 0;
  };
  struct Bracketed {
    std::uint64_t tick;
    std::int64_t ns;
    std::int64_t half_width_ticks;
  };

  int kernel_read(clockid_t id, timespec* ts);
  bool bracket(int clock, Bracketed& out);
  void anchor(std::uint64_t now_ticks);
  std::int64_t never_back(int clock, std::int64_t ns);

  TickSource ticks_;
  KernelClock kernel_;
  TscClockOptions options_;
  // Readers use the slot `current_` points to; anchor() fills the next one, then publishes it. A
  // slot is rewritten 3 anchors later (>= 300 ms): no reader is still in it.
  std::array<Calibration, 4> slots_{};
  std::atomic<const Calibration*> current_{nullptr};
  std::size_t next_slot_ = 0;
  std::atomic_flag anchoring_ = ATOMIC_FLAG_INIT;
  // The first anchor: the frequency's baseline.
  std::uint64_t first_tick_ = 0;
  std::int64_t first_mono_ns_ = 0;
  bool have_first_ = false;
  std::array<std::atomic<std::int64_t>, kClocks> last_ns_{};
};

// The process's clock behind clock_gettime, and why it is (not) on the TSC.
struct ProcessClockInfo {
  bool tsc = false;
  double kernel_read_ns = 0.0;  // median cost of the kernel's clock_gettime, measured at start
  const char* reason = "";
};
ProcessClockInfo process_clock_info();

// The CPU's TSC runs at a constant rate in every power state (CPUID 0x80000007 EDX bit 8).
bool cpu_has_invariant_tsc();

}  // namespace plantar::clock
