// Host benchmark of the quaternion basics (the Google Benchmark wiring's first suite).
#include <benchmark/benchmark.h>

#include "plantar/common/quaternion.hpp"

namespace {

void BM_QuaternionProductFloat(benchmark::State& state) {
  plantar::Quaternionf a{0.9f, 0.1f, -0.3f, 0.2f};
  const plantar::Quaternionf b = plantar::Quaternionf{0.7f, -0.2f, 0.5f, 0.1f}.normalized();
  for (auto _ : state) {
    a = a * b;
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_QuaternionProductFloat);

void BM_QuaternionRotateFloat(benchmark::State& state) {
  const plantar::Quaternionf q = plantar::Quaternionf{0.7f, -0.2f, 0.5f, 0.1f}.normalized();
  Eigen::Vector3f v(0.3f, -1.0f, 2.0f);
  for (auto _ : state) {
    v = q.rotate(v);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_QuaternionRotateFloat);

}  // namespace
