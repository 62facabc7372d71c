// Host ns per motor-driver ISR (issue 5, Measure). A closed-loop run on the sim (enable, a 30 deg
// step, then a 5 Hz sine; the same scenario as the QEMU replay) is recorded once; the benchmark
// replays its sensor samples and commands through a fresh MotorDriver and times on_pwm_period
// only (the plant is not in the loop). Counters: current-loop periods and joint-loop periods
// separately, as in the QEMU instruction counts.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "joint_closed_loop.hpp"
#include "motor_replay.hpp"

namespace {

namespace md = plantar::motor_driver;
namespace replay = plantar::test::replay;

struct Recording {
  std::vector<plantar::hw::MotorSensorSample> samples;
  std::vector<replay::Event> events;
};

const Recording& recording() {
  static const Recording r = [] {
    constexpr std::uint32_t kPeriods = 20000;  // 1 s
    constexpr double kPi = 3.14159265358979323846;
    plantar::test::ClosedLoop loop;
    Recording out;
    const auto divider = static_cast<std::uint32_t>(loop.config_copy.joint_rate_divider);
    for (std::uint32_t k = 0; k < kPeriods; ++k) {
      if (k == 20) {
        loop.driver.control(md::NodeControl::kEnable);
        out.events.push_back({k, replay::EventKind::kControl,
                              static_cast<std::uint8_t>(md::NodeControl::kEnable), 0, 0.0f, 0.0f,
                              0.0f});
      }
      if (k >= 20 && k % divider == 0) {
        const double t = static_cast<double>(k) * loop.board.period_s();
        const md::JointReference ref =
            k < kPeriods / 2
                ? md::JointReference{static_cast<float>(30 * kPi / 180), 0.0f, 0.0f}
                : md::JointReference{
                      static_cast<float>((30 + 10 * std::sin(2 * kPi * 5 * t)) * kPi / 180),
                      static_cast<float>(10 * kPi / 180 * 2 * kPi * 5 * std::cos(2 * kPi * 5 * t)),
                      0.0f};
        loop.driver.command(ref);
        out.events.push_back({k, replay::EventKind::kCommand, 0, 0, ref.position_rad,
                              ref.velocity_rad_s, ref.torque_ff_Nm});
      }
      loop.board.run_periods(1);
      out.samples.push_back(loop.app.last_sample());
    }
    return out;
  }();
  return r;
}

// Cost of the two steady_clock reads around a timed call, s.
double clock_bracket_s() {
  constexpr int kReads = 100000;
  double total = 0;
  for (int i = 0; i < kReads; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto t1 = std::chrono::steady_clock::now();
    total += std::chrono::duration<double>(t1 - t0).count();
  }
  return total / kReads;
}

// Times each enabled period's on_pwm_period; arg 0: current-loop-only periods, 1: joint-loop
// periods. Manual timing (iteration time = the sum over one replay of that kind's periods);
// counter ns_per_isr: per call, the clock reads' own cost subtracted.
void BM_MotorDriverOnPwmPeriod(benchmark::State& state) {
  const Recording& r = recording();
  const bool joint_periods = state.range(0) == 1;
  const auto divider = static_cast<std::uint64_t>(md::kDefaultConfig.joint_rate_divider);
  const double bracket_s = clock_bracket_s();
  double total_s = 0;
  double calls = 0;
  for (auto _ : state) {
    md::MotorDriver driver(md::kDefaultConfig);
    std::uint32_t next = 0;
    double seconds = 0;
    for (std::uint32_t k = 0; k < r.samples.size(); ++k) {
      next = replay::deliver_events(driver, r.events.data(),
                                    static_cast<std::uint32_t>(r.events.size()), next, k,
                                    [](const replay::Event&, std::uint8_t) {});
      const auto t0 = std::chrono::steady_clock::now();
      const plantar::hw::PwmCommand c = driver.on_pwm_period(r.samples[k]);
      const auto t1 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(c);
      const md::DriverStatus s = driver.status();
      if (s.state == md::DriveState::kOperationEnabled &&
          (s.periods % divider == 0u) == joint_periods) {
        seconds += std::chrono::duration<double>(t1 - t0).count();
        calls += 1;
      }
    }
    total_s += seconds;
    state.SetIterationTime(seconds);
  }
  state.counters["ns_per_isr"] = calls > 0 ? (total_s / calls - bracket_s) * 1e9 : 0.0;
  state.counters["clock_bracket_ns"] = bracket_s * 1e9;
}
BENCHMARK(BM_MotorDriverOnPwmPeriod)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// The ISR without the timer calls inside the loop: every period of the recording (coast,
// current-only and joint periods); counter s_per_isr = time / 20000 periods.
void BM_MotorDriverReplayAllPeriods(benchmark::State& state) {
  const Recording& r = recording();
  for (auto _ : state) {
    md::MotorDriver driver(md::kDefaultConfig);
    std::uint32_t next = 0;
    for (std::uint32_t k = 0; k < r.samples.size(); ++k) {
      next = replay::deliver_events(driver, r.events.data(),
                                    static_cast<std::uint32_t>(r.events.size()), next, k,
                                    [](const replay::Event&, std::uint8_t) {});
      benchmark::DoNotOptimize(driver.on_pwm_period(r.samples[k]));
    }
  }
  state.counters["s_per_isr"] = benchmark::Counter(
      static_cast<double>(r.samples.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MotorDriverReplayAllPeriods)->Unit(benchmark::kMicrosecond);

}  // namespace
