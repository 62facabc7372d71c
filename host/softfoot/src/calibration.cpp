// The IMU mounting calibration (seed 001 §IV: mounting offsets against a known posture) and its
// refusals (issue 26): a calibration taken on a loaded or moving foot would bake the posture
// change into the offsets and bias every later estimate (the experiment measures how much).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "plantar/softfoot/estimator.hpp"

namespace plantar::softfoot {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double wrap(double a) {
  return std::remainder(a, 2.0 * 3.14159265358979323846);
}

std::string degrees(double rad) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f deg", rad / kDeg);
  return text;
}

bool usable(const Quaterniond& q, bool valid, double max_norm_error) {
  return valid && std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) &&
         std::isfinite(q.z) && std::abs(q.norm() - 1.0) <= max_norm_error;
}

}  // namespace

void SoftFootEstimator::calibrate(std::span<const ImuFrame> frames, const BodyAngles& reference,
                                  double measured_load_N) {
  for (const double a : reference) {
    if (!std::isfinite(a)) {
      throw std::invalid_argument("SoftFootEstimator::calibrate: non-finite reference angle");
    }
  }
  if (std::isfinite(measured_load_N) && measured_load_N > settings_.max_calibration_load_N) {
    throw CalibrationRefused(CalibrationRefusal::kLoaded, -1,
                             "SoftFootEstimator::calibrate: refused, the foot carries " +
                                 std::to_string(measured_load_N) + " N (at most " +
                                 std::to_string(settings_.max_calibration_load_N) +
                                 " N): the mounting calibration needs the unloaded foot");
  }
  std::array<double, kImuCount> sum{}, low{}, high{};
  low.fill(INFINITY);
  high.fill(-INFINITY);
  int used = 0;
  for (const ImuFrame& frame : frames) {
    std::array<double, kImuCount> err{};
    bool ok = true;
    for (int i = 0; i < kImuCount && ok; ++i) {
      const Quaterniond& q = frame.orientation[i];
      ok = usable(q, frame.valid[i], settings_.max_quaternion_norm_error);
      if (ok) {
        const ImuPlaneAngle a = imu_sagittal_angle(q.normalized());
        err[i] =
            wrap(a.angle_rad - reference[model_.imus[i].body] - model_.imus[i].mounting_angle_rad);
      }
    }
    if (!ok) continue;
    for (int i = 0; i < kImuCount; ++i) {
      sum[i] += err[i];
      low[i] = std::min(low[i], err[i]);
      high[i] = std::max(high[i], err[i]);
    }
    ++used;
  }
  if (used == 0) {
    throw CalibrationRefused(CalibrationRefusal::kNoUsableFrame, -1,
                             "SoftFootEstimator::calibrate: no frame with every IMU usable");
  }
  std::array<double, kImuCount> offsets{};
  for (int i = 0; i < kImuCount; ++i) {
    if (high[i] - low[i] > settings_.max_calibration_spread_rad) {
      throw CalibrationRefused(CalibrationRefusal::kMoving, i,
                               "SoftFootEstimator::calibrate: refused, IMU " + std::to_string(i) +
                                   " moved by " + degrees(high[i] - low[i]) +
                                   " over the frames (at most " +
                                   degrees(settings_.max_calibration_spread_rad) +
                                   "): the foot is not at rest");
    }
    offsets[i] = sum[i] / used;
    if (std::abs(offsets[i]) > settings_.max_mounting_offset_rad) {
      throw CalibrationRefused(
          CalibrationRefusal::kNotReference, i,
          "SoftFootEstimator::calibrate: refused, IMU " + std::to_string(i) + " is " +
              degrees(offsets[i]) + " off the reference posture (mounting tolerance " +
              degrees(settings_.max_mounting_offset_rad) +
              "): the foot is not unloaded in its reference posture, or the IMU is loose");
    }
  }
  offsets_ = offsets;
}

void SoftFootEstimator::set_mounting_offsets(const std::array<double, kImuCount>& offsets_rad) {
  for (int i = 0; i < kImuCount; ++i) {
    if (!(std::abs(offsets_rad[i]) <= settings_.max_mounting_offset_rad)) {
      throw std::invalid_argument("SoftFootEstimator::set_mounting_offsets: IMU " +
                                  std::to_string(i) + " offset " + std::to_string(offsets_rad[i]) +
                                  " rad is not finite or beyond the mounting tolerance " +
                                  std::to_string(settings_.max_mounting_offset_rad) + " rad");
    }
  }
  offsets_ = offsets_rad;
}

}  // namespace plantar::softfoot
