// Latency distribution in fixed memory (the daemon's frame-in -> DDS-out latency): 1 us bins up
// to 10 ms, 100 us bins up to 1 s, one bin beyond. The daemon used to keep every sample (8 bytes
// each, up to ~1000 a second) in a vector capped at 2 million: its memory grew by up to ~30 MB
// an hour until the cap (found while building the soak run of issue 12). Percentiles are exact
// to the bin: 1 us below 10 ms, 100 us below 1 s.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace plantar::plantard {

class LatencyHistogram {
 public:
  static constexpr std::size_t kFineBins = 10000;   // [0, 10 ms) in 1 us
  static constexpr std::size_t kCoarseBins = 9900;  // [10 ms, 1 s) in 100 us

  // A latency in microseconds; negative or NaN samples are not latencies and are ignored.
  void add(double us) {
    if (!(us >= 0)) return;
    ++bins_[bin_of(us)];
    ++count_;
  }
  std::uint64_t count() const { return count_; }
  // The p-quantile (0..1), the lower edge of its bin (0 without samples): the sample of rank
  // floor(p (n - 1)), as std::nth_element on the samples would give, to the bin.
  double percentile(double p) const {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(std::floor(p * static_cast<double>(count_ - 1)));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < bins_.size(); ++b) {
      seen += bins_[b];
      if (seen > rank) return lower_edge_us(b);
    }
    return lower_edge_us(bins_.size() - 1);
  }

 private:
  static std::size_t bin_of(double us) {
    if (us < static_cast<double>(kFineBins)) return static_cast<std::size_t>(us);
    const double coarse = (us - static_cast<double>(kFineBins)) / 100.0;
    if (coarse < static_cast<double>(kCoarseBins))
      return kFineBins + static_cast<std::size_t>(coarse);
    return kFineBins + kCoarseBins;  // 1 s and more
  }
  static double lower_edge_us(std::size_t b) {
    if (b < kFineBins) return static_cast<double>(b);
    return static_cast<double>(kFineBins) + 100.0 * static_cast<double>(b - kFineBins);
  }

  std::array<std::uint64_t, kFineBins + kCoarseBins + 1> bins_{};
  std::uint64_t count_ = 0;
};

}  // namespace plantar::plantard
