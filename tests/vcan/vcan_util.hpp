// Helpers for the programs that run inside the vcan kernel: checks that count failures, child
// processes (can-utils as the reference peer, ip link), clocks, percentiles.
#pragma once

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

extern char** environ;

namespace plantar::vcan {

inline int g_failures = 0;

#define VCAN_CHECK(cond)                                          \
  do {                                                            \
    if (!(cond)) {                                                \
      std::printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond); \
      ++::plantar::vcan::g_failures;                              \
    }                                                             \
  } while (0)

#define VCAN_CHECK_EQ(a, b)                                                            \
  do {                                                                                 \
    const auto va_ = (a);                                                              \
    const auto vb_ = (b);                                                              \
    if (!(va_ == vb_)) {                                                               \
      std::printf("FAIL %s:%d: %s == %s (%lld vs %lld)\n", __FILE__, __LINE__, #a, #b, \
                  static_cast<long long>(va_), static_cast<long long>(vb_));           \
      ++::plantar::vcan::g_failures;                                                   \
    }                                                                                  \
  } while (0)

#define VCAN_CHECK_NEAR(a, b, tol)                                                           \
  do {                                                                                       \
    const double va_ = (a);                                                                  \
    const double vb_ = (b);                                                                  \
    if (!(va_ - vb_ <= (tol) && vb_ - va_ <= (tol))) {                                       \
      std::printf("FAIL %s:%d: %s ~ %s (%g vs %g)\n", __FILE__, __LINE__, #a, #b, va_, vb_); \
      ++::plantar::vcan::g_failures;                                                         \
    }                                                                                        \
  } while (0)

inline int finish(const char* name) {
  std::printf("%s: %s (%d failure%s)\n", name, g_failures == 0 ? "PASS" : "FAIL", g_failures,
              g_failures == 1 ? "" : "s");
  return g_failures == 0 ? 0 : 1;
}

// Starts a program (PATH lookup) with cwd `dir` (empty: unchanged); returns its pid.
inline pid_t spawn(const std::vector<std::string>& args, const std::string& dir = {}) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

inline int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

inline int run(const std::vector<std::string>& args) {
  return wait_exit(spawn(args));
}

inline std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline void sleep_ms(int ms) {
  ::usleep(static_cast<useconds_t>(ms) * 1000U);
}

inline double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

inline std::string hex(const std::uint8_t* data, std::size_t n) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[data[i] >> 4];
    s += digits[data[i] & 0xF];
  }
  return s;
}

}  // namespace plantar::vcan
