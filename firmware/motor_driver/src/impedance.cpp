#include "plantar/motor_driver/impedance.hpp"

#include <cmath>

namespace plantar::motor_driver {
namespace {

float toward(float value, float target, float max_step) {
  return value + std::fmax(-max_step, std::fmin(max_step, target - value));
}

}  // namespace

void GainSlew::reset(float kp_Nm_per_rad, float kd_Nms_per_rad) {
  kp_ = kp_Nm_per_rad;
  kd_ = kd_Nms_per_rad;
}

void GainSlew::step(float kp_target, float kd_target) {
  kp_ = toward(kp_, kp_target, kKpSlewPerPeriod);
  kd_ = toward(kd_, kd_target, kKdSlewPerPeriod);
}

float ModeBlend::step() {
  if (done_ < kModeBlendPeriods) {
    ++done_;
  }
  return static_cast<float>(done_) / static_cast<float>(kModeBlendPeriods);
}

}  // namespace plantar::motor_driver
