// TscClock against a fake counter and kernel (exact arithmetic), and against this machine's own
// vDSO clock (natively a fast, accurate reference) through the real TSC.
#include <plantar/clock/tsc_clock.hpp>

#include <gtest/gtest.h>

#include <x86intrin.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <thread>
#include <vector>

namespace {

using plantar::clock::TscClock;
using plantar::clock::TscClockOptions;

std::int64_t ns_of(const timespec& ts) {
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

// A fake machine: the counter runs at 3 ticks per ns; each counter read advances the time by
// `step_ns`; the kernel reports monotonic time, realtime = monotonic + 1.7e18 ns, boottime =
// monotonic + 5 s. `jump_ticks` is added to the counter (a virtual machine moved).
struct FakeMachine {
  static inline std::int64_t now_ns = 1'000'000'000;
  static inline std::int64_t step_ns = 1000;
  static inline std::int64_t jump_ticks = 0;
  static inline int kernel_calls = 0;
  static inline bool kernel_fails = false;
  static inline double kernel_rate = 1.0;  // the kernel's clock against the counter's nominal

  static void reset() {
    kernel_rate = 1.0;
    now_ns = 1'000'000'000;
    step_ns = 1000;
    jump_ticks = 0;
    kernel_calls = 0;
    kernel_fails = false;
  }
  static std::uint64_t ticks() {
    now_ns += step_ns;
    return static_cast<std::uint64_t>(3 * now_ns + jump_ticks);
  }
  static int kernel(clockid_t id, timespec* ts) {
    ++kernel_calls;
    if (kernel_fails) {
      errno = EINVAL;
      return -1;
    }
    std::int64_t v = std::llround(static_cast<double>(now_ns) * kernel_rate);
    if (id == CLOCK_REALTIME) v += 1'700'000'000'000'000'000;
    if (id == CLOCK_BOOTTIME) v += 5'000'000'000;
    if (id == CLOCK_PROCESS_CPUTIME_ID) v = 42;
    ts->tv_sec = static_cast<time_t>(v / 1'000'000'000);
    ts->tv_nsec = static_cast<long>(v % 1'000'000'000);
    return 0;
  }
};

TscClockOptions fast_options() {
  TscClockOptions o;
  o.anchor_period_ns = 10'000'000;  // 10 ms
  o.min_baseline_ns = 50'000'000;   // 50 ms
  return o;
}

std::int64_t read_ns(TscClock& c, clockid_t id) {
  timespec ts{};
  EXPECT_EQ(c.read(id, &ts), 0);
  return ns_of(ts);
}

// Advances the fake time by `ns` in reads of `every_ns`.
void run_for(TscClock& c, std::int64_t ns, std::int64_t every_ns) {
  for (std::int64_t t = 0; t < ns; t += every_ns) {
    FakeMachine::now_ns += every_ns;
    read_ns(c, CLOCK_MONOTONIC);
  }
}

class TscClockOnAFakeMachine : public ::testing::Test {
 protected:
  TscClockOnAFakeMachine() { FakeMachine::reset(); }
  // 60 ms of reads every 1 ms: past the 50 ms baseline.
  void calibrate() {
    run_for(c, 60'000'000, 1'000'000);
    ASSERT_TRUE(c.calibrated());
  }
  TscClock c{FakeMachine::ticks, FakeMachine::kernel, fast_options()};
};

TEST_F(TscClockOnAFakeMachine, UsesTheKernelUntilTheFrequencyIsMeasuredThenTheCounter) {
  read_ns(c, CLOCK_MONOTONIC);
  EXPECT_FALSE(c.calibrated());
  run_for(c, 49'000'000, 1'000'000);
  EXPECT_FALSE(c.calibrated()) << "baseline shorter than 50 ms";
  run_for(c, 2'000'000, 1'000'000);
  ASSERT_TRUE(c.calibrated());
  EXPECT_NEAR(c.ns_per_tick(), 1.0 / 3.0, 1e-9);
  // Calibrated: reads cost no kernel call until the anchor is 10 ms old. Within half a counter
  // step: the fake kernel reads at its bracket's start, the anchor assumes the middle.
  const int calls = FakeMachine::kernel_calls;
  for (int i = 0; i < 100; ++i) {
    FakeMachine::now_ns += 50'000;
    const std::int64_t truth = FakeMachine::now_ns + FakeMachine::step_ns;  // the read's tick
    EXPECT_NEAR(static_cast<double>(read_ns(c, CLOCK_MONOTONIC)), static_cast<double>(truth),
                FakeMachine::step_ns / 2 + 1.0);
  }
  EXPECT_EQ(FakeMachine::kernel_calls, calls);
}

TEST_F(TscClockOnAFakeMachine, EachClockKeepsItsOwnOffsetAndOthersGoToTheKernel) {
  calibrate();
  const std::int64_t mono = read_ns(c, CLOCK_MONOTONIC);
  const std::int64_t real = read_ns(c, CLOCK_REALTIME);
  const std::int64_t boot = read_ns(c, CLOCK_BOOTTIME);
  // Consecutive reads are one counter step (1 us) apart.
  EXPECT_NEAR(static_cast<double>(real - mono - 1'700'000'000'000'000'000),
              static_cast<double>(FakeMachine::step_ns), 2.0);
  EXPECT_NEAR(static_cast<double>(boot - mono - 5'000'000'000),
              static_cast<double>(2 * FakeMachine::step_ns), 2.0);
  EXPECT_EQ(read_ns(c, CLOCK_PROCESS_CPUTIME_ID), 42) << "CPU-time clocks are the kernel's";
}

TEST_F(TscClockOnAFakeMachine, ReAnchorsAndFollowsAKernelClockThatRunsAtAnotherRate) {
  FakeMachine::kernel_rate = 1.0 + 200e-6;  // the kernel's clock 200 ppm faster (NTP slewing)
  calibrate();
  // To the kernel's 1 ns resolution over the 50 ms baseline (2e-8 relative).
  EXPECT_NEAR(c.ns_per_tick(), FakeMachine::kernel_rate / 3.0, 1e-8);
  // 1 s of reads every 1 ms: within a counter step of the kernel's clock at the read.
  for (int i = 0; i < 1000; ++i) {
    FakeMachine::now_ns += 1'000'000;
    const std::int64_t v = read_ns(c, CLOCK_MONOTONIC);
    const double kernel = static_cast<double>(FakeMachine::now_ns) * FakeMachine::kernel_rate;
    ASSERT_NEAR(static_cast<double>(v), kernel, 1000.0 + 1.0);
  }
  EXPECT_GT(FakeMachine::kernel_calls, 100 * 3 * 3 - 50) << "a re-anchor every 10 ms";
}

TEST_F(TscClockOnAFakeMachine, ACounterJumpNeverShowsAndTheFrequencyIsMeasuredAgain) {
  calibrate();
  const std::int64_t before = read_ns(c, CLOCK_MONOTONIC);
  FakeMachine::jump_ticks = 3 * std::int64_t{3'600'000'000'000};  // the counter leaps 1 h
  const std::int64_t after = read_ns(c, CLOCK_MONOTONIC);
  EXPECT_GE(after, before);
  EXPECT_LT(after - before, 10'000'000) << "no extrapolation across the jump";
  EXPECT_FALSE(c.calibrated()) << "the baseline restarts";
  run_for(c, 60'000'000, 1'000'000);
  ASSERT_TRUE(c.calibrated());
  FakeMachine::now_ns += 1'000'000;
  EXPECT_NEAR(static_cast<double>(read_ns(c, CLOCK_MONOTONIC)),
              static_cast<double>(FakeMachine::now_ns), 2000.0);
}

TEST_F(TscClockOnAFakeMachine, MonotonicNeverGoesBackEvenWhenTheKernelDoes) {
  const std::int64_t first = read_ns(c, CLOCK_MONOTONIC);
  FakeMachine::now_ns -= 500'000;  // an uncalibrated read that would go back 0.5 ms
  EXPECT_GE(read_ns(c, CLOCK_MONOTONIC), first);
}

TEST_F(TscClockOnAFakeMachine, AKernelErrorIsPassedOnWithErrno) {
  FakeMachine::kernel_fails = true;
  timespec ts{};
  errno = 0;
  EXPECT_EQ(c.read(CLOCK_MONOTONIC, &ts), -1);
  EXPECT_EQ(errno, EINVAL);
  EXPECT_FALSE(c.calibrated());
}

// ---- the real TSC against this machine's vDSO clock ---------------------------------------
std::uint64_t rdtsc() {
  return __rdtsc();
}
int vdso_clock(clockid_t id, timespec* ts) {
  return ::clock_gettime(id, ts);
}

TEST(TscClockOnThisMachine, AgreesWithTheVdsoClockAndNeverGoesBackAcrossThreads) {
  if (!plantar::clock::cpu_has_invariant_tsc()) GTEST_SKIP() << "no invariant TSC: never used";
  TscClockOptions o;
  o.min_baseline_ns = 200'000'000;
  TscClock c(rdtsc, vdso_clock, o);
  timespec ts{};
  const auto start = std::chrono::steady_clock::now();
  while (!c.calibrated()) {
    ASSERT_EQ(c.read(CLOCK_MONOTONIC, &ts), 0);
    ASSERT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  }
  // Each TSC read lies between two vDSO reads around it, within the anchor's uncertainty and
  // a 20 us allowance for the frequency error over an anchor period (100 ms x 200 ppm).
  std::vector<std::thread> threads;
  std::vector<std::int64_t> worst(4, 0);
  std::vector<int> backwards(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      std::int64_t last = 0;
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(600);
      while (std::chrono::steady_clock::now() < until) {
        timespec a{}, v{}, b{};
        ::clock_gettime(CLOCK_MONOTONIC, &a);
        c.read(CLOCK_MONOTONIC, &v);
        ::clock_gettime(CLOCK_MONOTONIC, &b);
        const std::int64_t value = ns_of(v);
        const std::int64_t off = std::max(ns_of(a) - value, value - ns_of(b));
        worst[static_cast<std::size_t>(t)] = std::max(worst[static_cast<std::size_t>(t)], off);
        if (value < last) ++backwards[static_cast<std::size_t>(t)];
        last = value;
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(backwards[static_cast<std::size_t>(t)], 0);
    EXPECT_LT(worst[static_cast<std::size_t>(t)], c.anchor_uncertainty_ns() + 20'000)
        << "thread " << t;
  }
}

}  // namespace
