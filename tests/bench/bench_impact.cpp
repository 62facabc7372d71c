// The whole impact-controller cycle of seed 002 Alg. 1 (model, RLS, contact-space bounds, MPC,
// task QP) and its contact-space-bounds part, on the states of a recorded closed-loop approach
// and impact (the simulated Panda, config/impact.toml's scene). Counters median_us / p99_us
// are over the individual cycles (wall clock), cpu_* over the thread's CPU time.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "impact_loop.hpp"

namespace {

using namespace plantar;

struct RecordedState {
  sim::PandaVector q, qd;
  double force_N;
};

mpc::ImpactControllerConfig bench_config() {
  mpc::ImpactControllerConfig c;
  c.prior_stiffness_N_per_m = 1000;
  c.prior_damping_Ns_per_m = 25;
  c.bounds.z_max_m = 0.09;
  c.gains.posture_weight = 1e-4;
  c.plan_at_rest = true;
  return c;
}

struct Recording {
  sim::PandaParams params;
  sim::PandaVector q0;
  std::vector<RecordedState> states;
};

// 1.5 s of the closed loop: the approach (MPC tracked) and the first 0.8 s of contact.
const Recording& recording() {
  static const Recording rec = [] {
    Recording r{sim::load_panda_params(sim::default_panda_config_path()), {}, {}};
    const Eigen::Vector3d start(0.55, 0.0, 0.70);
    r.q0 = test::pose_at(r.params.dynamics(), start);
    const test::SoftObject dice{1000.0, 25.0, start - Eigen::Vector3d(0, 0, 0.46), 0.5, 3};
    test::ImpactLoop loop(r.params, dice, bench_config(), r.q0);
    for (int k = 0; k < 1500; ++k) {
      r.states.push_back({loop.plant().q(), loop.plant().qd(), loop.plant().contact_force_N()});
      loop.cycle();
    }
    return r;
  }();
  return rec;
}

double thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e9 + static_cast<double>(t.tv_nsec);
}

void report(benchmark::State& state, std::vector<double>& ns, const std::string& prefix) {
  if (ns.empty()) return;
  std::sort(ns.begin(), ns.end());
  state.counters[prefix + "median_us"] = ns[ns.size() / 2] * 1e-3;
  state.counters[prefix + "p99_us"] = ns[std::min(ns.size() - 1, ns.size() * 99 / 100)] * 1e-3;
}

// Steps through the recording in order (warm starts see a realistic sequence), restarting a
// fresh controller at the end.
template <typename Body>
void cycles(benchmark::State& state, Body&& body) {
  const Recording& rec = recording();
  std::vector<double> wall, cpu;
  wall.reserve(1 << 20);
  cpu.reserve(1 << 20);
  std::size_t k = 0;
  for (auto _ : state) {
    const RecordedState& s = rec.states[k];
    const double c0 = thread_cpu_ns();
    const auto t0 = std::chrono::steady_clock::now();
    body(s, k);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_ns();
    if (wall.size() < wall.capacity()) {
      wall.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
    k = (k + 1) % rec.states.size();
  }
  report(state, wall, "");
  report(state, cpu, "cpu_");
}

void BM_ImpactControllerCycle(benchmark::State& state) {
  const Recording& rec = recording();
  const sim::PandaDynamics model = rec.params.dynamics();
  auto controller = std::make_unique<mpc::ImpactController>(
      model, rec.params.limits, bench_config(), rec.q0, model.chain().forward(rec.q0));
  cycles(state, [&](const RecordedState& s, std::size_t k) {
    if (k == 0) {
      state.PauseTiming();
      controller = std::make_unique<mpc::ImpactController>(model, rec.params.limits, bench_config(),
                                                           rec.q0, model.chain().forward(rec.q0));
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(controller->step(s.q, s.qd, s.force_N).tau);
  });
}
BENCHMARK(BM_ImpactControllerCycle);

void BM_ContactSpaceBounds(benchmark::State& state) {
  const Recording& rec = recording();
  const sim::PandaDynamics model = rec.params.dynamics();
  mpc::ContactBoundsComputer bounds(rec.params.limits);
  cycles(state, [&](const RecordedState& s, std::size_t) {
    const mpc::ArmState arm = test::arm_state(model, s.q, s.qd);
    benchmark::DoNotOptimize(bounds.compute(arm).bounds.zdot_max_mps);
  });
}
BENCHMARK(BM_ContactSpaceBounds);

}  // namespace
