// Walking stack (issue 10): the SRB MPC solve (seed 003 §4.2, 1.0 s horizon, re-solved every
// 1 ms: the bar is a median <= 1 ms), the whole controller step, and seed 000's WPG per step.
// The MPC problems are those of a recorded closed-loop walk (config/gait.toml, the SUNDIALS
// walking body under the MPC), solved in order so warm starts see the real sequence. Counters:
// median_us / p99_us over the individual solves (wall clock).
#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "gait_config.hpp"
#include "plantar/gait/wpg.hpp"
#include "walking_loop.hpp"

namespace {

using namespace plantar;

const test::GaitConfig& config() {
  static const test::GaitConfig c = test::load_gait_config();
  return c;
}

// The measurements of one MPC walk, every control period.
const std::vector<gait::RobotMeasurement>& recording() {
  static const std::vector<gait::RobotMeasurement> rec = [] {
    const test::GaitConfig& c = config();
    const gait::GaitPlan plan(c.gait, c.robot, c.control_period_s);
    gait::WalkingController controller(plan, c.controller);
    sim::WalkingBodyPlant plant(c.body, test::initial_state(plan), test::initial_feet(plan));
    std::vector<gait::RobotMeasurement> out;
    while (plant.time_s() < plan.duration_s()) {
      out.push_back(test::measure(plant));
      const gait::ControlCommand cmd = controller.step(out.back());
      for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
        if (cmd.lift[static_cast<std::size_t>(side)]) {
          plant.lift(side);
        }
      }
      plant.set_torques(cmd.tau_Nm);
      plant.advance(c.control_period_s);
    }
    return out;
  }();
  return rec;
}

void percentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) {
    return;
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["max_us"] = us.back();
}

struct MpcProblem {
  SrbState<double> x0;
  std::vector<gait::MpcKnot> knots;
};

// Arg: knots over the 1.0 s horizon.
void BM_SrbMpcSolve(benchmark::State& state) {
  test::GaitConfig c = config();
  c.controller.mpc.knots = static_cast<int>(state.range(0));
  const gait::GaitPlan plan(c.gait, c.robot, c.control_period_s);
  const gait::WalkingController knot_source(plan, c.controller);
  const BipedLegs<double> legs(c.robot.leg);
  std::vector<MpcProblem> problems;
  for (const gait::RobotMeasurement& m : recording()) {
    std::array<Eigen::Vector3d, 2> axes;
    for (std::size_t s = 0; s < 2; ++s) {
      axes[s] = m.rotation * legs.ankle_axis(static_cast<LegSide>(s), m.q_rad[s]);
    }
    problems.push_back({gait::srb_state(m.com_m, m.rotation, m.omega_world_rad_s,
                                        m.com_velocity_mps, c.robot.gravity_mps2),
                        knot_source.mpc_knots(m, m.contact, axes)});
  }
  auto mpc = std::make_unique<gait::SrbMpc>(c.controller.mpc, c.robot);
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t k = 0;
  int variables = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const gait::MpcSolution& sol = mpc->solve(problems[k].x0, problems[k].knots);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(sol.wrench[0].force_N.z());
    variables = std::max(variables, sol.variables);
    if (us.size() < us.capacity()) {
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    k = (k + 1) % problems.size();
  }
  percentiles(state, us);
  state.counters["max_variables"] = variables;
}
BENCHMARK(BM_SrbMpcSolve)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

// The whole controller step (knots, MPC, torques, swing PD) along the recorded walk.
void BM_WalkingControllerStep(benchmark::State& state) {
  const test::GaitConfig& c = config();
  const gait::GaitPlan plan(c.gait, c.robot, c.control_period_s);
  auto controller = std::make_unique<gait::WalkingController>(plan, c.controller);
  const auto& rec = recording();
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == 0) {
      state.PauseTiming();
      controller = std::make_unique<gait::WalkingController>(plan, c.controller);
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(controller->step(rec[k]).tau_Nm[0](0));
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) {
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    k = (k + 1) % rec.size();
  }
  percentiles(state, us);
}
BENCHMARK(BM_WalkingControllerStep)->Unit(benchmark::kMicrosecond);

// Seed 000's WPG over config/gait.toml's walk (both axes' QPs); time per footstep reported.
void BM_WpgPerStep(benchmark::State& state) {
  const test::GaitConfig& c = config();
  const gait::GaitPlan plan(c.gait, c.robot, c.control_period_s);
  for (auto _ : state) {
    const gait::WalkingPatternGenerator wpg(plan, c.wpg);
    benchmark::DoNotOptimize(wpg.report().cost[0]);
  }
  state.counters["footsteps"] = static_cast<double>(plan.footsteps().size());
  state.counters["per_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(plan.footsteps().size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WpgPerStep)->Unit(benchmark::kMillisecond);

}  // namespace
