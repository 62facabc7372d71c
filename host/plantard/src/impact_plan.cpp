#include "plantar/plantard/impact_plan.hpp"

namespace plantar::plantard {

ImpactMpcTracker::ImpactMpcTracker(const ImpactMpcSchedule& schedule)
    : schedule_(schedule),
      bounds_(bounds_of(schedule)),
      mpc_(schedule.mpc),
      period_s_(1.0 / schedule.rate_hz) {}

mpc::ContactBounds ImpactMpcTracker::bounds_of(const ImpactMpcSchedule& s) {
  mpc::ContactBounds b;
  b.z_min_m = 0.0;  // eq. 13: keep the contact
  b.z_max_m = s.max_penetration_m;
  b.zdot_min_mps = -s.max_velocity_mps;
  b.zdot_max_mps = s.max_velocity_mps;
  // P [z_ddot; f] <= p: z_ddot <= a, -z_ddot <= a, -f <= 0, f <= f_max.
  b.P.resize(4, 2);
  b.p.resize(4);
  b.P << 1, 0, -1, 0, 0, -1, 0, 1;
  b.p << s.max_deceleration_mps2, s.max_deceleration_mps2, 0.0, s.max_force_N;
  return b;
}

std::optional<mpc::MpcPlan> ImpactMpcTracker::step(double now_s) {
  if (!in_swing_ || now_s < next_s_) return std::nullopt;
  next_s_ = now_s + period_s_;
  mpc::MpcPlan plan = mpc_.plan(schedule_.material, bounds_);
  if (plan.status != mpc::MpcStatus::kOk) {
    // What the library leaves in a failed plan is not a plan: publish none of it.
    plan.pre_impact_velocity_mps = 0;
    plan.z_m.resize(0);
    plan.zdot_mps.resize(0);
    plan.zddot_mps2.resize(0);
    plan.force_N.resize(0);
    plan.u_mps2.resize(0);
  }
  return plan;
}

}  // namespace plantar::plantard
