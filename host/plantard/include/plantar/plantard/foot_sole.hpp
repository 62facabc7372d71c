// The sole deformation estimator (host/sole, seed 000) as plantard schedules it, one per foot:
// the walking stack's latest stance reference (F^d, Z^d) is stepped through the foot-pose Newton
// at most [sole] rate_hz times a second; a reference out of stance ends the stance, the next one
// in stance begins a new one at its touchdown place. A step that fails (a reference the sole
// cannot carry, no convergence) yields an invalid estimate with the reason; the estimator's
// state is then unchanged (PoseEstimator's guarantee).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "plantar/sole/fem.hpp"
#include "plantar/sole/pose.hpp"

namespace plantar::plantard {

struct StanceInput {
  bool in_stance = false;
  sole::StanceTarget target;
  Eigen::Vector2d touchdown_origin_m = Eigen::Vector2d::Zero();
  double touchdown_yaw_rad = 0;
  double time_s = 0;
};

struct SoleOutput {
  bool valid = false;
  std::string reason;
  sole::PoseSolution solution;  // valid only
  double time_s = 0;
};

class SoleTracker {
 public:
  SoleTracker(std::shared_ptr<const sole::CondensedSole> sole, double friction_coefficient,
              const Eigen::Vector3d& ankle_in_sole_m, const sole::PoseOptions& pose,
              const sole::ContactOptions& contact, double rate_hz);

  void set_reference(const StanceInput& input);
  // The estimate due at now_s (one per new reference, at most rate_hz), if any.
  std::optional<SoleOutput> step(double now_s);

 private:
  std::shared_ptr<const sole::CondensedSole> sole_;  // the estimator refers to it
  sole::PoseEstimator estimator_;
  double period_s_;
  std::optional<StanceInput> pending_;
  double next_s_ = 0;
};

}  // namespace plantar::plantard
