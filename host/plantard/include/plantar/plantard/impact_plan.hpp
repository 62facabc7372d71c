// Seed 002's impact-aware penetration MPC (host/mpc impact_mpc.hpp) as plantard schedules it,
// one per foot: while the foot is in swing (its latest StanceReference says in_stance false),
// the touchdown on the soft ground is planned at most [impact_mpc] rate_hz times a second and
// published on rt/plantar/<foot>_foot/impact_plan: the largest safe pre-impact velocity and the
// penetration, velocity, acceleration and force that follow it. A foot in stance (or never
// referenced: the robot stands) is not planned for.
//
// The ground (Kelvin-Voigt stiffness, damping, the leg's effective mass along the normal) and
// the contact-space bounds come from the configuration: a box |z_ddot| <= max_deceleration,
// 0 <= f <= max_force, |z_dot| <= max_velocity, 0 <= z <= max_penetration, the same at every
// step (the seed derives them from the Jacobian and the joint limits at the current
// configuration, mpc/contact_bounds.hpp, for a 7-joint arm; plantard has no leg model for it).
// An infeasible plan or bad parameters are a status, never NaN: the plan's sequences are then
// empty and the velocity 0.
#pragma once

#include <optional>

#include "plantar/mpc/impact_mpc.hpp"
#include "plantar/plantard/config.hpp"

namespace plantar::plantard {

class ImpactMpcTracker {
 public:
  explicit ImpactMpcTracker(const ImpactMpcSchedule& schedule);

  void set_swing(bool in_swing) { in_swing_ = in_swing; }
  bool in_swing() const { return in_swing_; }
  // The plan due at now_s (in swing, at most rate_hz), if any.
  std::optional<mpc::MpcPlan> step(double now_s);

  // The bounds planned with (public for tests).
  static mpc::ContactBounds bounds_of(const ImpactMpcSchedule& schedule);
  const ImpactMpcSchedule& schedule() const { return schedule_; }

 private:
  ImpactMpcSchedule schedule_;
  mpc::ContactBounds bounds_;
  mpc::ImpactMpc mpc_;
  double period_s_;
  bool in_swing_ = false;
  double next_s_ = 0;
};

}  // namespace plantar::plantard
