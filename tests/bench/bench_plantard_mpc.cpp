// What [walking_mpc] and [impact_mpc] add to a plantard tick when a plan is due: one
// WalkingMpcTracker step (seed 003's SRB MPC, 10 or 20 knots, both feet in stance, towards the
// standing reference from a disturbed trunk state; warm-started as in the daemon) and one
// ImpactMpcTracker step (seed 002's penetration MPC, config/plantard.toml's ground and bounds).
#include <cmath>

#include <benchmark/benchmark.h>

#include "plantar/plantard/config.hpp"
#include "plantar/plantard/impact_plan.hpp"
#include "plantar/plantard/walking_mpc.hpp"

namespace {

using namespace plantar;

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
  for (auto _ : state) {
    in.com_m.x() = 0.02 * std::sin(t);  // a new state each time, as from the estimator
    tracker.set_body(in);
    benchmark::DoNotOptimize(tracker.step(t));
    t += 1e-3;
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
