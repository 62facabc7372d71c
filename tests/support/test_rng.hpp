// Deterministic pseudo-random numbers for dual-target tests (no std::random on the MCU).
// xorshift32 (Marsaglia 2003): period 2^32 - 1, enough for test inputs, identical on every target.
#pragma once

#include <cstdint>

namespace plantar::test {

class XorShift32 {
 public:
  explicit constexpr XorShift32(std::uint32_t seed = 2463534242u) : state_(seed != 0 ? seed : 1u) {}

  constexpr std::uint32_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    return state_;
  }

  // Uniform in [0, 1) with 24 random bits (exact in float and double).
  template <typename T>
  constexpr T unit() {
    return static_cast<T>(next() >> 8) * (T(1) / T(16777216));
  }

  // Uniform in [lo, hi).
  template <typename T>
  constexpr T uniform(T lo, T hi) {
    return lo + (hi - lo) * unit<T>();
  }

 private:
  std::uint32_t state_;
};

// xorshift64* (Vigna 2016) with 53-bit doubles: for double-precision tests that want full-
// resolution uniforms. The state is the seed (must be non-zero).
struct XorShift64Star {
  std::uint64_t state;

  double uniform(double lo, double hi) {
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    const std::uint64_t r = state * 2685821657736338717ULL;
    return lo + (hi - lo) * static_cast<double>(r >> 11) * (1.0 / 9007199254740992.0);
  }
};

}  // namespace plantar::test
