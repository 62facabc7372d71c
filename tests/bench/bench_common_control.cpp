// Host benchmarks of the firmware control math: Madgwick updates (IMU board, per sample) and one
// FOC current-loop chain (motor driver, per PWM period), in float as on the MCUs.
#include <array>

#include <benchmark/benchmark.h>

#include "plantar/common/joint_control.hpp"
#include "plantar/common/madgwick.hpp"
#include "plantar/common/motor_math.hpp"

namespace {

// A short cycle of varied samples so the compiler cannot fold the update into a constant.
struct ImuSamples {
  std::array<Eigen::Vector3f, 16> gyro_rad_s;
  std::array<Eigen::Vector3f, 16> accel;
  std::array<Eigen::Vector3f, 16> mag;
  ImuSamples() {
    for (int i = 0; i < 16; ++i) {
      const float s = static_cast<float>(i) / 16.0f;
      gyro_rad_s[static_cast<std::size_t>(i)] = {0.1f + s, -0.2f * s, 0.05f};
      accel[static_cast<std::size_t>(i)] = {0.3f * s, -0.1f, 9.81f - s};
      mag[static_cast<std::size_t>(i)] = {20.0f, 3.0f * s, -40.0f};
    }
  }
};

void BM_Madgwick6AxisFloat(benchmark::State& state) {
  const ImuSamples samples;
  plantar::Madgwickf filter(plantar::MadgwickSettings<float>{0.1f, 1000.0f});
  std::size_t i = 0;
  for (auto _ : state) {
    filter.update_imu(samples.gyro_rad_s[i], samples.accel[i]);
    benchmark::DoNotOptimize(filter.quaternion());
    i = (i + 1) & 15u;
  }
}
BENCHMARK(BM_Madgwick6AxisFloat);

// The SoftFoot case: 13 independent filters per sample period (seed 001). The updates of
// different IMUs overlap in the pipeline, so this is the throughput per update, where the
// single-filter benchmark above is its latency (each update waits for the previous one).
void BM_Madgwick6AxisFloat13Imus(benchmark::State& state) {
  constexpr std::size_t kImus = 13;
  const ImuSamples samples;
  std::array<plantar::Madgwickf, kImus> filters;
  for (auto& f : filters) {
    f = plantar::Madgwickf(plantar::MadgwickSettings<float>{0.1f, 1000.0f});
  }
  std::size_t i = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < kImus; ++k) {
      filters[k].update_imu(samples.gyro_rad_s[(i + k) & 15u], samples.accel[(i + k) & 15u]);
      benchmark::DoNotOptimize(filters[k].quaternion());
    }
    i = (i + 1) & 15u;
  }
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kImus),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Madgwick6AxisFloat13Imus);

void BM_Madgwick9AxisFloat(benchmark::State& state) {
  const ImuSamples samples;
  plantar::Madgwickf filter(plantar::MadgwickSettings<float>{0.1f, 1000.0f});
  std::size_t i = 0;
  for (auto _ : state) {
    filter.update_marg(samples.gyro_rad_s[i], samples.accel[i], samples.mag[i]);
    benchmark::DoNotOptimize(filter.quaternion());
    i = (i + 1) & 15u;
  }
}
BENCHMARK(BM_Madgwick9AxisFloat);

// Clarke (two sensors) + Park + 2 PI + inverse Park + SVPWM, with or without the sin/cos of the
// electrical angle (on the MCU it may come from a table or the observer).
struct FocChain {
  plantar::PiController<float> pi_d{
      plantar::PiSettings<float>{0.8f, 380.0f, 480.0f, -27.0f, 27.0f}};
  plantar::PiController<float> pi_q{
      plantar::PiSettings<float>{0.8f, 380.0f, 480.0f, -27.0f, 27.0f}};
  plantar::SvpwmResult<float> step(float i_a, float i_b, const plantar::SinCos<float>& sc) {
    const plantar::Dq<float> i = plantar::park(plantar::clarke_two_phase(i_a, i_b), sc);
    const plantar::Dq<float> v{pi_d.update(0.0f - i.d, 5e-5f).output,
                               pi_q.update(10.0f - i.q, 5e-5f).output};
    return plantar::svpwm(plantar::inverse_park(v, sc), 48.0f);
  }
};

void BM_FocChainFloat(benchmark::State& state) {
  FocChain foc;
  float theta = 0.0f, i_a = 3.0f, i_b = -1.0f;
  for (auto _ : state) {
    const plantar::SvpwmResult<float> r = foc.step(i_a, i_b, plantar::SinCos<float>::of(theta));
    benchmark::DoNotOptimize(r);
    theta = plantar::wrap_to_pi(theta + 0.01f);
    i_a = 0.99f * i_a + 0.01f * r.duty_a;
    i_b = 0.99f * i_b - 0.01f * r.duty_b;
  }
}
BENCHMARK(BM_FocChainFloat);

void BM_FocChainPrecomputedSinCosFloat(benchmark::State& state) {
  FocChain foc;
  const plantar::SinCos<float> sc = plantar::SinCos<float>::of(0.7f);
  float i_a = 3.0f, i_b = -1.0f;
  for (auto _ : state) {
    const plantar::SvpwmResult<float> r = foc.step(i_a, i_b, sc);
    benchmark::DoNotOptimize(r);
    i_a = 0.99f * i_a + 0.01f * r.duty_a;
    i_b = 0.99f * i_b - 0.01f * r.duty_b;
  }
}
BENCHMARK(BM_FocChainPrecomputedSinCosFloat);

void BM_UkJointFloat(benchmark::State& state) {
  const plantar::UkJointController<float> law(5.0f, plantar::UkGains<float>{20.0f, 0.5f, -0.23f});
  plantar::UkJointInput<float> in;
  in.inertia_nominal_kgm2 = 0.79f;
  in.rho_rad_s2 = 8.0f;
  for (auto _ : state) {
    const plantar::UkJointOutput<float> out = law.update(in);
    benchmark::DoNotOptimize(out);
    in.position_rad += 1e-4f * out.tau_Nm;
  }
}
BENCHMARK(BM_UkJointFloat);

}  // namespace
