// Host benchmark of the SoftFoot estimator (issue 7; bar <= 20 us per sample): one sample, 13 IMU
// quaternions -> sagittal angles -> closed-chain refinement -> A(Θ) f = b(Θ) (36 x 36 LU +
// condition estimate) -> forces.
// The postures are the simulator's for seed 001 §V's experiment (obstacle under phalanx 3,
// 15 mm), seen through the simulated IMUs (noise, mounting errors, Madgwick, Q15). Parts: the
// assembly alone and the LU alone, to see where the time goes.
#include <benchmark/benchmark.h>

#include <Eigen/LU>
#include <vector>

#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/estimator.hpp"
#include "plantar/softfoot/statics.hpp"

namespace {

using namespace plantar;

struct Fixture {
  sim::SoftFootSimulator sim{sim::load_softfoot_params(sim::default_softfoot_config_path())};
  std::vector<softfoot::ImuFrame> frames;
  softfoot::SoftFootEstimator estimator{sim.params().model};

  Fixture() {
    const auto& m = sim.params().model;
    const auto zero = sim.zero_load();
    sim::SoftFootImuSimulator imus(sim.params(), 11, 0.3);
    imus.start_up(zero.angles());
    const std::vector<softfoot::ImuFrame> cal{imus.measure(zero.angles(), 0)};
    estimator.calibrate(cal, zero.angles());
    const sim::Terrain terrain{{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, 0.013},
                               {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, 0.013},
                               {m.pads[3].centre_m.x(), 0.009, 0.015}};
    const auto eq = sim.solve(terrain, 12.0);
    for (int i = 0; i < 16; ++i) {
      frames.push_back(imus.measure(eq.angles(), i));
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

softfoot::StaticsSystem zero_load_statics() {
  Fixture& f = fixture();
  const auto& m = f.sim.params().model;
  softfoot::StaticsSystem sys;
  softfoot::assemble_statics(m, softfoot::poses_from_angles(m, f.sim.zero_load().angles()),
                             softfoot::moment_references(m), 0.1, sys);
  return sys;
}

void BM_SoftFootEstimate(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t k = 0;
  for (auto _ : state) {
    const softfoot::SoftFootEstimate e = f.estimator.estimate(f.frames[k++ % f.frames.size()]);
    benchmark::DoNotOptimize(e.forces.contact_N.data());
    if (!e.valid) {
      state.SkipWithError("invalid estimate");
      break;
    }
  }
}
BENCHMARK(BM_SoftFootEstimate);

void BM_SoftFootAssemble(benchmark::State& state) {
  Fixture& f = fixture();
  const auto& m = f.sim.params().model;
  const auto refs = softfoot::moment_references(m);
  const auto poses = softfoot::poses_from_angles(m, f.sim.zero_load().angles());
  softfoot::StaticsSystem sys;
  for (auto _ : state) {
    softfoot::assemble_statics(m, poses, refs, 0.1, sys);
    benchmark::DoNotOptimize(sys.a.data());
  }
}
BENCHMARK(BM_SoftFootAssemble);

void BM_SoftFootLu(benchmark::State& state) {
  const softfoot::StaticsSystem sys = zero_load_statics();
  softfoot::StaticsLu lu;
  for (auto _ : state) {
    lu.factor(sys.a);
    const softfoot::StaticsVector x = lu.solve(sys.b);
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(lu.rcond());
  }
}
BENCHMARK(BM_SoftFootLu);

// Eigen's dense LU on the same system, for comparison.
void BM_SoftFootEigenLu(benchmark::State& state) {
  const softfoot::StaticsSystem sys = zero_load_statics();
  for (auto _ : state) {
    const Eigen::PartialPivLU<softfoot::StaticsMatrix> lu(sys.a);
    const softfoot::StaticsVector x = lu.solve(sys.b);
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(lu.rcond());
  }
}
BENCHMARK(BM_SoftFootEigenLu);

}  // namespace
