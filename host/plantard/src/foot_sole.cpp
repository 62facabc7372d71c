#include "plantar/plantard/foot_sole.hpp"

#include <exception>

namespace plantar::plantard {

SoleTracker::SoleTracker(std::shared_ptr<const sole::CondensedSole> sole,
                         double friction_coefficient, const Eigen::Vector3d& ankle_in_sole_m,
                         const sole::PoseOptions& pose, const sole::ContactOptions& contact,
                         double rate_hz)
    : sole_(std::move(sole)),
      estimator_(*sole_, friction_coefficient, ankle_in_sole_m, pose, contact),
      period_s_(1.0 / rate_hz) {}

void SoleTracker::set_reference(const StanceInput& input) {
  pending_ = input;
}

std::optional<SoleOutput> SoleTracker::step(double now_s) {
  if (!pending_ || now_s < next_s_) return std::nullopt;
  const StanceInput in = *pending_;
  pending_.reset();
  next_s_ = now_s + period_s_;
  if (!in.in_stance) {
    estimator_.end_stance();
    return std::nullopt;  // in the air: nothing to estimate
  }
  if (!estimator_.in_stance()) estimator_.begin_stance(in.touchdown_origin_m, in.touchdown_yaw_rad);
  SoleOutput out;
  out.time_s = in.time_s;
  try {
    out.solution = estimator_.step(in.target);
    out.valid = true;
  } catch (const std::exception& e) {
    out.reason = e.what();
  }
  return out;
}

}  // namespace plantar::plantard
