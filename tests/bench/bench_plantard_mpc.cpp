// What [walking_mpc] and [impact_mpc] add to a plantard tick when a plan is due: one
// WalkingMpcTracker step (seed 003's SRB MPC, 10 or 20 knots, both feet in stance, towards the
// standing reference from a disturbed trunk state; warm-started as in the daemon) and one
// ImpactMpcTracker step (seed 002's penetration MPC, config/plantard.toml's ground and bounds).
#include <algorithm>
#include <cmath>
#include <ctime>
#include <vector>

#include <benchmark/benchmark.h>

#include "plantar/plantard/config.hpp"
#include "plantar/plantard/impact_plan.hpp"
#include "plantar/plantard/walking_mpc.hpp"

namespace {

using namespace plantar;

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

const plantard::PlantardConfig& shipped() {
  static const plantard::PlantardConfig c =
      plantard::load_config(PLANTAR_CONFIG_DIR "/plantard.toml");
  return c;
}

// Arg: knots over the 1.0 s horizon (plantard.toml: 10; gait.toml: 20).
void BM_WalkingMpcTrackerStep(benchmark::State& state) {
  gait::GaitFile gait = *shipped().walking_mpc->loaded;
  gait.mpc.knots = static_cast<int>(state.range(0));
  plantard::WalkingMpcTracker tracker(gait, 1e6);
  plantard::BodyInput in;
  in.com_m = {0.02, -0.01, 0.88};
  in.velocity_mps = {0.05, 0.02, -0.01};
  double t = 0;
  std::vector<double> cpu_us;
  cpu_us.reserve(1 << 20);
  for (auto _ : state) {
    in.com_m.x() = 0.02 * std::sin(t);  // a new state each time, as from the estimator
    tracker.set_body(in);
    const double c0 = thread_cpu_us();
    benchmark::DoNotOptimize(tracker.step(t));
    if (cpu_us.size() < cpu_us.capacity()) {
      cpu_us.push_back(thread_cpu_us() - c0);
    }
    t += 1e-3;
  }
  // Every step's thread CPU time (the shared VM's preemption left out): median and p99.
  std::sort(cpu_us.begin(), cpu_us.end());
  if (!cpu_us.empty()) {
    state.counters["cpu_median_us"] = cpu_us[cpu_us.size() / 2];
    state.counters["cpu_p99_us"] = cpu_us[std::min(cpu_us.size() - 1, cpu_us.size() * 99 / 100)];
  }
}
BENCHMARK(BM_WalkingMpcTrackerStep)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);

void BM_ImpactMpcTrackerStep(benchmark::State& state) {
  plantard::ImpactMpcSchedule s = *shipped().impact_mpc;
  s.rate_hz = 1e6;
  plantard::ImpactMpcTracker tracker(s);
  tracker.set_swing(true);
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.step(t));
    t += 1e-3;
  }
}
BENCHMARK(BM_ImpactMpcTrackerStep)->Unit(benchmark::kMicrosecond);

}  // namespace
