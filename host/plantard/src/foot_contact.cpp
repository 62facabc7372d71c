#include "plantar/plantard/foot_contact.hpp"

#include <filesystem>
#include <stdexcept>

#include "plantar/softfoot/calibration_store.hpp"

namespace plantar::plantard {

FootContactTracker::FootContactTracker(const softfoot::SoftFootConfig& config,
                                       const SoftFootSchedule& schedule)
    : config_(config), schedule_(schedule), estimator_(config.model) {}

bool FootContactTracker::use_calibration_file(const std::string& path) {
  calibration_file_ = path;
  if (!std::filesystem::exists(path)) {
    note_ = "no stored calibration in " + path + ": waiting for the unloaded foot";
    return false;
  }
  try {
    estimator_.set_mounting_offsets(softfoot::load_mounting_calibration(path));
  } catch (const std::exception& e) {
    note_ = std::string("stored calibration not used (") + e.what() +
            "): waiting for the unloaded foot";
    return false;
  }
  phase_ = FootPhase::kEstimating;
  note_.clear();
  return true;
}

std::optional<softfoot::SoftFootEstimate> FootContactTracker::on_message(const can::ImuQuatA& m,
                                                                         double) {
  pending_.a = m;
  have_a_ = true;
  have_b_ = false;
  return std::nullopt;
}

std::optional<softfoot::SoftFootEstimate> FootContactTracker::on_message(const can::ImuQuatB& m,
                                                                         double) {
  pending_.b = m;
  have_b_ = have_a_ && m.alive_counter == pending_.a.alive_counter;
  return std::nullopt;
}

// C closes the board's cycle: a frame only from A, B, C of the same cycle (a lost frame in
// between drops the set, never mixes two cycles).
std::optional<softfoot::SoftFootEstimate> FootContactTracker::on_message(const can::ImuQuatC& m,
                                                                         double time_s) {
  pending_.c = m;
  const bool complete = have_a_ && have_b_ && m.alive_counter == pending_.a.alive_counter;
  have_a_ = have_b_ = false;
  if (!complete) return std::nullopt;
  return on_complete(time_s);
}

bool FootContactTracker::all_valid(const softfoot::ImuFrame& f) {
  for (const bool v : f.valid) {
    if (!v) return false;
  }
  return true;
}

std::optional<softfoot::SoftFootEstimate> FootContactTracker::on_complete(double time_s) {
  const softfoot::ImuFrame frame = softfoot::imu_frame_from_can(pending_, time_s);
  if (phase_ != FootPhase::kEstimating) {
    calibration_step(frame, time_s);
    return std::nullopt;
  }
  if (time_s < next_estimate_s_) return std::nullopt;
  const double period_s = 1.0 / schedule_.rate_hz;
  // On the grid while frames keep up; after a gap, a period from now (no burst).
  next_estimate_s_ += period_s;
  if (next_estimate_s_ < time_s) next_estimate_s_ = time_s + period_s;
  return estimator_.estimate(frame);
}

void FootContactTracker::calibration_step(const softfoot::ImuFrame& frame, double time_s) {
  if (!all_valid(frame)) {
    restart_calibration("waiting for every IMU to be valid");
    return;
  }
  if (valid_since_s_ < 0) valid_since_s_ = time_s;
  if (time_s - valid_since_s_ < schedule_.settle_s) return;
  phase_ = FootPhase::kCalibrating;
  calibration_frames_.push_back(frame);
  if (time_s - valid_since_s_ < schedule_.settle_s + schedule_.calibration_s) return;
  try {
    estimator_.calibrate(calibration_frames_, config_.unloaded_angles_rad);
  } catch (const std::invalid_argument& e) {
    restart_calibration(std::string("calibration failed: ") + e.what());
    return;
  }
  calibration_frames_.clear();
  calibration_frames_.shrink_to_fit();
  phase_ = FootPhase::kEstimating;
  next_estimate_s_ = time_s;
  note_.clear();
  if (!calibration_file_.empty()) {
    try {
      softfoot::save_mounting_calibration(calibration_file_, estimator_.mounting_offsets_rad());
    } catch (const softfoot::CalibrationFileError& e) {
      note_ = std::string("calibrated, but not stored: ") + e.what();
    }
  }
}

void FootContactTracker::restart_calibration(const std::string& why) {
  phase_ = FootPhase::kWaiting;
  valid_since_s_ = -1;
  calibration_frames_.clear();
  note_ = why;
}

}  // namespace plantar::plantard
