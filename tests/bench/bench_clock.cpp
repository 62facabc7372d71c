// One clock read three ways (host/clock): the kernel's system call, the process's clock_gettime
// (host/clock's: the vDSO natively, the TSC where the kernel's read is slow, as in User-Mode
// Linux), and TscClock on the TSC directly. Run natively and inside User-Mode Linux
// (tests/vcan/uml_run.sh -- build/host/tests/bench/bench_clock) to compare.
#include <sys/syscall.h>
#include <unistd.h>
#include <x86intrin.h>

#include <benchmark/benchmark.h>
#include <plantar/clock/tsc_clock.hpp>

namespace {

int kernel_clock(clockid_t id, timespec* ts) {
  return static_cast<int>(syscall(SYS_clock_gettime, id, ts));
}
std::uint64_t rdtsc() {
  return __rdtsc();
}

void BM_ClockKernelSyscall(benchmark::State& state) {
  timespec ts{};
  for (auto _ : state) benchmark::DoNotOptimize(kernel_clock(CLOCK_MONOTONIC, &ts));
}
BENCHMARK(BM_ClockKernelSyscall);

void BM_ClockProcessClockGettime(benchmark::State& state) {
  timespec ts{};
  for (auto _ : state) benchmark::DoNotOptimize(::clock_gettime(CLOCK_MONOTONIC, &ts));
  state.SetLabel(plantar::clock::process_clock_info().tsc ? "tsc" : "kernel (vDSO)");
}
BENCHMARK(BM_ClockProcessClockGettime);

void BM_ClockTscClockRead(benchmark::State& state) {
  plantar::clock::TscClockOptions o;
  o.min_baseline_ns = 100'000'000;
  plantar::clock::TscClock clock(rdtsc, kernel_clock, o);
  timespec ts{};
  while (!clock.calibrated()) clock.read(CLOCK_MONOTONIC, &ts);
  for (auto _ : state) benchmark::DoNotOptimize(clock.read(CLOCK_MONOTONIC, &ts));
}
BENCHMARK(BM_ClockTscClockRead);

}  // namespace
