// Host benchmarks of the IMU board's robust mode (issue 27: <= 100 ns per sample): the
// quasi-inertial filter (common/quasi_inertial_filter.hpp) in float, one filter (latency) and 13
// interleaved (throughput per update, the board's case), and its Q30 variant
// (quasi_inertial_fixed.hpp). Each filter first runs past its 3 s start-up mean, so the low-pass,
// correction and in-motion bias paths are what is timed. BM_Madgwick6AxisFloat
// (bench_common_control.cpp) is the baseline on the same samples.
#include <array>
#include <cstdint>

#include <benchmark/benchmark.h>

#include "plantar/common/quasi_inertial_filter.hpp"
#include "plantar/common/quasi_inertial_fixed.hpp"

namespace {

constexpr float kRate_Hz = 1000.0f;
constexpr std::size_t kSamples = 16;

// Gentle rotation (below the 1 rad/s gate) and a tilted, slightly accelerated gravity.
struct Samples {
  std::array<Eigen::Vector3f, kSamples> gyro_rad_s;
  std::array<Eigen::Vector3f, kSamples> accel_mps2;
  std::array<std::array<std::int32_t, 3>, kSamples> gyro_units;   // 1e-5 rad/s
  std::array<std::array<std::int32_t, 3>, kSamples> accel_units;  // 1e-3 m/s²
  Samples() {
    for (std::size_t i = 0; i < kSamples; ++i) {
      const float s = static_cast<float>(i) / static_cast<float>(kSamples);
      gyro_rad_s[i] = {0.1f + 0.5f * s, -0.2f * s, 0.05f};
      accel_mps2[i] = {0.3f * s, -0.1f, 9.81f - s};
      for (int k = 0; k < 3; ++k) {
        gyro_units[i][static_cast<std::size_t>(k)] =
            static_cast<std::int32_t>(gyro_rad_s[i][k] * 1e5f);
        accel_units[i][static_cast<std::size_t>(k)] =
            static_cast<std::int32_t>(accel_mps2[i][k] * 1e3f);
      }
    }
  }
};

plantar::QuasiInertialSettings<float> settings() {
  plantar::QuasiInertialSettings<float> s;
  s.sample_rate_Hz = kRate_Hz;
  return s;
}

template <typename Update>
void warm_up(Update update) {
  for (std::size_t k = 0; k < static_cast<std::size_t>(4 * kRate_Hz); ++k) {
    update(k & (kSamples - 1));
  }
}

void BM_QuasiInertialFloat(benchmark::State& state) {
  const Samples samples;
  plantar::QuasiInertialFilterf f;
  f.configure(settings());
  const auto update = [&](std::size_t i) {
    f.update_imu(samples.gyro_rad_s[i], samples.accel_mps2[i]);
  };
  warm_up(update);
  std::size_t i = 0;
  for (auto _ : state) {
    update(i);
    benchmark::DoNotOptimize(f.quaternion());
    i = (i + 1) & (kSamples - 1);
  }
}
BENCHMARK(BM_QuasiInertialFloat);

void BM_QuasiInertialFloat13Imus(benchmark::State& state) {
  constexpr std::size_t kImus = 13;
  const Samples samples;
  std::array<plantar::QuasiInertialFilterf, kImus> filters;
  for (auto& f : filters) {
    f.configure(settings());
    warm_up([&](std::size_t i) { f.update_imu(samples.gyro_rad_s[i], samples.accel_mps2[i]); });
  }
  std::size_t i = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < kImus; ++k) {
      const std::size_t j = (i + k) & (kSamples - 1);
      filters[k].update_imu(samples.gyro_rad_s[j], samples.accel_mps2[j]);
      benchmark::DoNotOptimize(filters[k].quaternion());
    }
    i = (i + 1) & (kSamples - 1);
  }
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kImus),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_QuasiInertialFloat13Imus);

void BM_QuasiInertialQ30(benchmark::State& state) {
  const Samples samples;
  plantar::QuasiInertialFixed f;
  f.configure({settings(), 1e-5f, 1e-3f});
  const auto update = [&](std::size_t i) {
    const std::int32_t g[3] = {samples.gyro_units[i][0], samples.gyro_units[i][1],
                               samples.gyro_units[i][2]};
    const std::int32_t a[3] = {samples.accel_units[i][0], samples.accel_units[i][1],
                               samples.accel_units[i][2]};
    f.update(g, a);
  };
  warm_up(update);
  std::size_t i = 0;
  for (auto _ : state) {
    update(i);
    std::int32_t q[4] = {};
    f.q30(q);
    benchmark::DoNotOptimize(q);
    i = (i + 1) & (kSamples - 1);
  }
}
BENCHMARK(BM_QuasiInertialQ30);

}  // namespace
