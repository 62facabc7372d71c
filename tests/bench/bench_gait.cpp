// Walking stack (issue 10): the SRB MPC solve (seed 003 §4.2, 1.0 s horizon, re-solved every
// 1 ms: the bar is a median <= 1 ms), the whole controller step, and seed 000's WPG per step.
// The MPC problems are those of a recorded closed-loop walk (config/gait.toml, the SUNDIALS
// walking body under the MPC), solved in order so warm starts see the real sequence. Counters:
// median_us / p99_us over the individual solves (wall clock), cpu_* the thread's CPU time.
// BM_SrbMpcWalk compares the dense condensed QP and the Riccati recursion (issue 30) over
// 10 / 20 / 40 / 80 knots.
#include <algorithm>
#include <chrono>
#include <ctime>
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

// The MPC problems of the recorded walk with `knots` knots, in order.
std::vector<MpcProblem> walk_problems(int knots) {
  test::GaitConfig c = config();
  c.controller.mpc.knots = knots;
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
  return problems;
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

// Args: knots over the 1.0 s horizon, solver (0 dense, 1 riccati), stride (1: every control
// period of the walk; > 1: every stride-th problem, for the slow 80-knot dense QP). One
// benchmark iteration is the whole walk, solved in order so that warm starts see the real
// sequence; every solve is timed (wall: median_us, p99_us, max_us; the thread's CPU time:
// cpu_median_us, cpu_p99_us, which on this shared 2-core VM leaves out preemption).
// riccati_share: solves answered by the Riccati recursion; max_rel_diff_vs_dense: largest
// difference of any knot's inputs from the dense QP's, relative to max(1, |u|), over the walk
// (every problem up to 40 knots, every 25th at 80).
void BM_SrbMpcWalk(benchmark::State& state) {
  const int knots = static_cast<int>(state.range(0));
  const auto solver = state.range(1) == 1 ? gait::MpcSolver::kRiccati : gait::MpcSolver::kDense;
  const auto stride = static_cast<std::size_t>(state.range(2));
  const std::vector<MpcProblem> problems = walk_problems(knots);
  const test::GaitConfig& c = config();
  test::GaitConfig ck = c;
  ck.controller.mpc.knots = knots;
  auto mpc = std::make_unique<gait::SrbMpc>(ck.controller.mpc, c.robot, solver);
  std::vector<double> wall, cpu;
  double riccati = 0, solves = 0, max_diff = 0;
  bool first = true;
  for (auto _ : state) {
    gait::SrbMpc dense(ck.controller.mpc, c.robot, gait::MpcSolver::kDense);
    for (std::size_t k = 0; k < problems.size(); k += stride) {
      const double c0 = thread_cpu_us();
      const auto t0 = std::chrono::steady_clock::now();
      const gait::MpcSolution& sol = mpc->solve(problems[k].x0, problems[k].knots);
      const auto t1 = std::chrono::steady_clock::now();
      cpu.push_back(thread_cpu_us() - c0);
      wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      benchmark::DoNotOptimize(sol.wrench[0].force_N.z());
      riccati += sol.riccati ? 1 : 0;
      solves += 1;
      // The check, outside the timing (every 25th problem at 80 knots: 6 ms per dense solve).
      if (first && solver == gait::MpcSolver::kRiccati && (knots <= 40 || k % 25 == 0)) {
        state.PauseTiming();
        const gait::MpcSolution& d = dense.solve(problems[k].x0, problems[k].knots);
        for (std::size_t i = 0; i < d.inputs.size() && i < sol.inputs.size(); ++i) {
          max_diff = std::max(max_diff, (d.inputs[i] - sol.inputs[i]).cwiseAbs().maxCoeff() /
                                            std::max(1.0, d.inputs[i].cwiseAbs().maxCoeff()));
        }
        state.ResumeTiming();
      }
    }
    first = false;
  }
  percentiles(state, wall);
  std::sort(cpu.begin(), cpu.end());
  state.counters["cpu_median_us"] = cpu[cpu.size() / 2];
  state.counters["cpu_p99_us"] = cpu[std::min(cpu.size() - 1, cpu.size() * 99 / 100)];
  state.counters["solves_per_walk"] = solves / static_cast<double>(state.iterations());
  state.counters["riccati_share"] = riccati / solves;
  if (solver == gait::MpcSolver::kRiccati) {
    state.counters["max_rel_diff_vs_dense"] = max_diff;
  }
}
BENCHMARK(BM_SrbMpcWalk)
    ->ArgNames({"knots", "riccati", "stride"})
    ->Args({10, 0, 1})->Args({10, 1, 1})
    ->Args({20, 0, 1})->Args({20, 1, 1})
    ->Args({40, 0, 1})->Args({40, 1, 1})
    ->Args({80, 0, 25})->Args({80, 1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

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
