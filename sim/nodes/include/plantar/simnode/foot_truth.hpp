// What plantar-sim-imu --truth writes, and the comparison of DDS contact estimates with it: the
// profile's holds (a load kept constant for a while) with the simulated equilibrium, and the
// estimates averaged over each hold (its first settle_s skipped: the Madgwick filters and the
// posture need that to follow a change of load).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace plantar::simnode {

struct FootHold {
  std::string foot;
  double from_s = 0, to_s = 0;  // profile time
  double load_N = 0, tendon_N = 0;
  std::vector<double> pads_N;
  // Filled by compare_holds:
  int samples = 0, valid = 0;
  double load_est_N = 0, tendon_est_N = 0;
  std::vector<double> pads_est_N;
  double max_pad_error_N = 0;
};

struct FootTruth {
  std::int64_t start_realtime_ns = 0;
  std::vector<FootHold> holds;  // loads > 0 held for at least min_hold_s
};

// Throws std::runtime_error for a file that is not what plantar-sim-imu writes.
FootTruth read_foot_truth(const std::string& path, double min_hold_s = 1.5);

struct ContactSample {
  std::string foot;
  std::int64_t stamp_ns;
  bool valid;
  double load_N, tendon_N;
  std::vector<double> pads_N;
};

// Averages the valid samples of each hold (from its start + settle_s to its end).
void compare_holds(FootTruth& truth, const std::vector<ContactSample>& samples,
                   double settle_s = 0.7);

}  // namespace plantar::simnode
