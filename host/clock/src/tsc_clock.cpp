#include "plantar/clock/tsc_clock.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#if defined(__x86_64__)
#include <cpuid.h>
#include <dlfcn.h>
#include <x86intrin.h>
#endif

namespace plantar::clock {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::size_t kMonotonic = 1;
constexpr std::array<clockid_t, 3> kKernelIds = {CLOCK_REALTIME, CLOCK_MONOTONIC, CLOCK_BOOTTIME};
// A re-anchor that finds the clock this far from the extrapolation means the counter jumped
// (a virtual machine moved to another host): the frequency is measured again from scratch.
constexpr std::int64_t kJumpNs = 1'000'000;

// The calibrated clock a clock id is read from, or -1: the kernel's.
int calibrated_index(clockid_t id) {
  switch (id) {
    case CLOCK_REALTIME:
    case CLOCK_REALTIME_COARSE:
      return 0;
    case CLOCK_MONOTONIC:
    case CLOCK_MONOTONIC_COARSE:
      return 1;
    case CLOCK_BOOTTIME:
      return 2;
    default:
      return -1;
  }
}

std::int64_t to_ns(const timespec& ts) {
  return std::int64_t{ts.tv_sec} * kNsPerS + ts.tv_nsec;
}

void from_ns(std::int64_t ns, timespec* ts) {
  ts->tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts->tv_nsec = static_cast<long>(ns % kNsPerS);
  if (ts->tv_nsec < 0) {  // before the epoch: normalise as the kernel does
    ts->tv_nsec += kNsPerS;
    --ts->tv_sec;
  }
}

}  // namespace

TscClock::TscClock(TickSource ticks, KernelClock kernel, TscClockOptions options)
    : ticks_(ticks), kernel_(kernel), options_(options) {}

int TscClock::kernel_read(clockid_t id, timespec* ts) {
  return kernel_(id, ts);
}

bool TscClock::bracket(int clock, Bracketed& out) {
  bool have = false;
  for (int i = 0; i < options_.bracket_tries; ++i) {
    timespec ts{};
    const std::uint64_t before = ticks_();
    if (kernel_read(kKernelIds[static_cast<std::size_t>(clock)], &ts) != 0) return false;
    const std::uint64_t after = ticks_();
    const auto half = static_cast<std::int64_t>((after - before) / 2);
    if (!have || half < out.half_width_ticks) {
      out = {before + static_cast<std::uint64_t>(half), to_ns(ts), half};
      have = true;
    }
  }
  return have;
}

void TscClock::anchor(std::uint64_t now_ticks) {
  Calibration next{};
  for (std::size_t k = 0; k < kClocks; ++k) {
    Bracketed b{};
    if (!bracket(static_cast<int>(k), b)) return;  // the kernel refused: keep what there is
    next.tick[k] = b.tick;
    next.ns[k] = b.ns;
    if (k == kMonotonic) next.uncertainty_ns = b.half_width_ticks;  // ticks, scaled below
  }
  const Calibration* old = current_.load(std::memory_order_acquire);
  if (old != nullptr && old->ns_per_tick > 0.0) {
    const auto since = static_cast<double>(
        static_cast<std::int64_t>(next.tick[kMonotonic] - old->tick[kMonotonic]));
    const auto predicted =
        old->ns[kMonotonic] + static_cast<std::int64_t>(std::llround(since * old->ns_per_tick));
    if (std::llabs(predicted - next.ns[kMonotonic]) > kJumpNs) have_first_ = false;
  }
  if (!have_first_ || now_ticks < first_tick_) {
    first_tick_ = next.tick[kMonotonic];
    first_mono_ns_ = next.ns[kMonotonic];
    have_first_ = true;
  }
  const std::int64_t baseline_ns = next.ns[kMonotonic] - first_mono_ns_;
  const std::uint64_t baseline_ticks = next.tick[kMonotonic] - first_tick_;
  if (baseline_ns >= options_.min_baseline_ns && baseline_ticks > 0) {
    next.ns_per_tick = static_cast<double>(baseline_ns) / static_cast<double>(baseline_ticks);
    next.stale_after_ticks = static_cast<std::uint64_t>(
        static_cast<double>(options_.anchor_period_ns) / next.ns_per_tick);
    next.refuse_after_ticks = 2 * next.stale_after_ticks;
    next.uncertainty_ns = std::llround(static_cast<double>(next.uncertainty_ns) * next.ns_per_tick);
  } else {
    next.uncertainty_ns = 0;  // not calibrated: reads are the kernel's
  }
  Calibration& slot = slots_[next_slot_];
  next_slot_ = (next_slot_ + 1) % slots_.size();
  slot = next;
  current_.store(&slot, std::memory_order_release);
}

std::int64_t TscClock::never_back(int clock, std::int64_t ns) {
  if (clock == 0) return ns;  // CLOCK_REALTIME may be stepped back by its owner
  std::atomic<std::int64_t>& last = last_ns_[static_cast<std::size_t>(clock)];
  std::int64_t previous = last.load(std::memory_order_relaxed);
  while (ns > previous) {
    if (last.compare_exchange_weak(previous, ns, std::memory_order_relaxed)) return ns;
  }
  return previous;
}

int TscClock::read(clockid_t id, timespec* ts) {
  const int k = calibrated_index(id);
  if (k < 0) return kernel_read(id, ts);
  const auto index = static_cast<std::size_t>(k);
  const Calibration* c = current_.load(std::memory_order_acquire);
  if (c != nullptr && c->ns_per_tick > 0.0) {
    auto since = static_cast<std::int64_t>(ticks_() - c->tick[index]);
    if (since >= static_cast<std::int64_t>(c->stale_after_ticks) &&
        !anchoring_.test_and_set(std::memory_order_acquire)) {
      anchor(ticks_());
      anchoring_.clear(std::memory_order_release);
      c = current_.load(std::memory_order_acquire);
      since = static_cast<std::int64_t>(ticks_() - c->tick[index]);
    }
    const auto limit = static_cast<std::int64_t>(c->refuse_after_ticks);
    if (c->ns_per_tick > 0.0 && since < limit && since > -limit) {
      const std::int64_t ns =
          c->ns[index] + std::llround(static_cast<double>(since) * c->ns_per_tick);
      from_ns(never_back(k, ns), ts);
      return 0;
    }
  }
  if (kernel_read(id, ts) != 0) return -1;
  const std::int64_t ns = to_ns(*ts);
  // Not calibrated yet: anchor first, then again once the baseline is long enough.
  if ((c == nullptr || (c->ns_per_tick == 0.0 && ns - c->ns[index] >= options_.min_baseline_ns)) &&
      !anchoring_.test_and_set(std::memory_order_acquire)) {
    anchor(ticks_());
    anchoring_.clear(std::memory_order_release);
  }
  const std::int64_t kept = never_back(k, ns);
  if (kept != ns) from_ns(kept, ts);
  return 0;
}

bool TscClock::calibrated() const {
  const Calibration* c = current_.load(std::memory_order_acquire);
  return c != nullptr && c->ns_per_tick > 0.0;
}

double TscClock::ns_per_tick() const {
  const Calibration* c = current_.load(std::memory_order_acquire);
  return c == nullptr ? 0.0 : c->ns_per_tick;
}

std::int64_t TscClock::anchor_uncertainty_ns() const {
  const Calibration* c = current_.load(std::memory_order_acquire);
  return c == nullptr ? 0 : c->uncertainty_ns;
}

#if defined(__x86_64__)
bool cpu_has_invariant_tsc() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (__get_cpuid(0x80000007U, &a, &b, &c, &d) == 0) return false;
  return (d & (1U << 8)) != 0;
}
#else
bool cpu_has_invariant_tsc() {
  return false;
}
#endif

}  // namespace plantar::clock

// ---- the process's clock_gettime -------------------------------------------------------------
// Sanitizer builds keep the C library's (their runtimes intercept the clock themselves), and so
// does every CPU but x86-64 (no TSC to read).
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
namespace plantar::clock {
namespace {

std::uint64_t read_tsc() {
  return __rdtsc();
}

struct ProcessClock {
  TscClock::KernelClock kernel = nullptr;
  ProcessClockInfo info;
  alignas(TscClock) unsigned char storage[sizeof(TscClock)];
  TscClock* tsc = nullptr;

  ProcessClock() {
    kernel = reinterpret_cast<TscClock::KernelClock>(dlsym(RTLD_NEXT, "clock_gettime"));
    info.kernel_read_ns = measure_kernel_read_ns();
    const char* mode = std::getenv("PLANTAR_TSC_CLOCK");
    const bool forced_off = mode != nullptr && std::strcmp(mode, "0") == 0;
    const bool forced_on = mode != nullptr && std::strcmp(mode, "1") == 0;
    if (forced_off) {
      info.reason = "PLANTAR_TSC_CLOCK=0";
    } else if (!cpu_has_invariant_tsc()) {
      info.reason = "no invariant TSC";
    } else if (!forced_on && info.kernel_read_ns <= 1000.0) {
      info.reason = "the kernel's clock_gettime is fast (vDSO)";
    } else {
      tsc = new (storage) TscClock(read_tsc, kernel);  // never destroyed: threads read at exit
      info.tsc = true;
      info.reason = forced_on ? "PLANTAR_TSC_CLOCK=1" : "the kernel's clock_gettime is slow";
    }
  }

  // The cheapest of 5 batches of 8 reads: a preemption inflates a batch, never the minimum.
  double measure_kernel_read_ns() const {
    if (kernel == nullptr) return 0.0;
    constexpr int kReads = 8;
    double best = 0.0;
    for (int batch = 0; batch < 5; ++batch) {
      timespec first{}, ts{}, last{};
      kernel(CLOCK_MONOTONIC, &first);
      for (int i = 0; i < kReads; ++i) kernel(CLOCK_MONOTONIC, &ts);
      kernel(CLOCK_MONOTONIC, &last);
      const double each = static_cast<double>(to_ns(last) - to_ns(first)) / (kReads + 1);
      if (batch == 0 || each < best) best = each;
    }
    return best;
  }
};

ProcessClock& process_clock() {
  alignas(ProcessClock) static unsigned char storage[sizeof(ProcessClock)];
  static ProcessClock* clock = new (storage) ProcessClock();  // never destroyed, as above
  return *clock;
}

}  // namespace

ProcessClockInfo process_clock_info() {
  return process_clock().info;
}

}  // namespace plantar::clock

extern "C" int clock_gettime(clockid_t id, timespec* ts) noexcept {
  plantar::clock::ProcessClock& p = plantar::clock::process_clock();
  if (p.tsc != nullptr) return p.tsc->read(id, ts);
  if (p.kernel != nullptr) return p.kernel(id, ts);
  errno = ENOSYS;
  return -1;
}
#else
namespace plantar::clock {
ProcessClockInfo process_clock_info() {
  return {false, 0.0, "the C library's clock_gettime"};
}
}  // namespace plantar::clock
#endif
