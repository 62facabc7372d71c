// The SoftFoot estimator as plantard schedules it, one per IMU board: the board's ImuQuatA/B/C of
// one cycle (same alive counter) become an ImuFrame; the first calibration_s of frames in which
// every IMU is valid, after settle_s, calibrate the IMU mountings against the unloaded posture
// (the foot must hang unloaded then: see config/plantard.toml [softfoot]); after that a complete
// frame is estimated at most rate_hz times a second. Times are the frames' (kernel receive time,
// or the log's on replay), so a replay reproduces the live estimates.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "plantar/can/messages.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/softfoot/estimator.hpp"
#include "plantar/softfoot/imu_frame_can.hpp"
#include "plantar/softfoot/model_config.hpp"

namespace plantar::plantard {

enum class FootPhase { kWaiting, kCalibrating, kEstimating };

class FootContactTracker {
 public:
  FootContactTracker(const softfoot::SoftFootConfig& config, const SoftFootSchedule& schedule);

  // Feed the board's decoded quaternion messages in arrival order, with the frame time (s).
  // Returns an estimate when one is due.
  std::optional<softfoot::SoftFootEstimate> on_message(const can::ImuQuatA& m, double time_s);
  std::optional<softfoot::SoftFootEstimate> on_message(const can::ImuQuatB& m, double time_s);
  std::optional<softfoot::SoftFootEstimate> on_message(const can::ImuQuatC& m, double time_s);

  // A mounting calibration kept on disk (issue 26, softfoot/calibration_store.hpp): if `path`
  // holds a usable one the tracker estimates at once, without an unloaded foot; every calibration
  // it makes from then on is saved there. False (still waiting for the unloaded foot, with
  // calibration_note() saying why) if the file is missing or unusable.
  bool use_calibration_file(const std::string& path);

  FootPhase phase() const { return phase_; }
  // Why the calibration has not happened yet, or failed last (empty when calibrated).
  const std::string& calibration_note() const { return note_; }

 private:
  std::optional<softfoot::SoftFootEstimate> on_complete(double time_s);
  void calibration_step(const softfoot::ImuFrame& frame, double time_s);
  void restart_calibration(const std::string& why);
  static bool all_valid(const softfoot::ImuFrame& f);

  softfoot::SoftFootConfig config_;
  SoftFootSchedule schedule_;
  softfoot::SoftFootEstimator estimator_;
  softfoot::ImuQuatMessages pending_{};
  bool have_a_ = false, have_b_ = false;
  FootPhase phase_ = FootPhase::kWaiting;
  double valid_since_s_ = -1;
  std::vector<softfoot::ImuFrame> calibration_frames_;
  double next_estimate_s_ = 0;
  std::string note_ = "waiting for every IMU to be valid";
  std::string calibration_file_;  // empty: calibrations are not stored
};

}  // namespace plantar::plantard
