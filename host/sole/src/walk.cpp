#include "plantar/sole/walk.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <Eigen/Geometry>

#include "plantar/sole/errors.hpp"

namespace plantar::sole {
namespace {

// 5th-order smooth step: 0 -> 1 on [0, 1] with zero slope and curvature at both ends.
double smoothstep5(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

}  // namespace

class HeelToToeWalk::FootReference : public StanceReference {
 public:
  FootReference(const HeelToToeWalk& walk, Foot foot) : walk_(walk), foot_(foot) {}
  std::optional<StanceTarget> target(double t_s) const override {
    for (const auto& step : walk_.footsteps()) {
      if (step.foot == foot_ && t_s >= step.land_s && t_s <= step.takeoff_s) {
        return walk_.target(step, t_s);
      }
    }
    return std::nullopt;
  }

 private:
  const HeelToToeWalk& walk_;
  Foot foot_;
};

HeelToToeWalk::HeelToToeWalk(const WalkParams& p) : params_(p) {
  const bool ok = p.body_mass_kg > 0 && p.steps >= 1 && p.steps <= 1000 && p.step_period_s > 0 &&
                  p.double_support_s > 0 && p.double_support_s < p.step_period_s &&
                  p.zmp_heel_m < p.zmp_toe_m && p.fore_aft_force_ratio >= 0 &&
                  p.min_force_ratio > 0 && p.min_force_ratio < 1 && p.swing_clearance_m >= 0 &&
                  p.sample_period_s > 0 && p.gravity_mps2 > 0 && std::isfinite(p.step_length_m) &&
                  std::isfinite(p.step_width_m);
  if (!ok) {
    throw SoleError(
        "heel-to-toe walk: inconsistent parameters (positive times with the double "
        "support shorter than a step, heel behind toe, ratios in range)");
  }
  for (int k = 0; k <= p.steps; ++k) {
    Footstep f;
    f.foot = k % 2 == 0 ? Foot::kLeft : Foot::kRight;
    const double side = f.foot == Foot::kLeft ? 0.5 : -0.5;
    f.position_m = Eigen::Vector2d(k * p.step_length_m, side * p.step_width_m);
    f.land_s = k * p.step_period_s;
    f.takeoff_s = f.land_s + p.step_period_s + p.double_support_s;
    footsteps_.push_back(f);
  }
  references_.push_back(std::make_unique<FootReference>(*this, Foot::kLeft));
  references_.push_back(std::make_unique<FootReference>(*this, Foot::kRight));
}

HeelToToeWalk::~HeelToToeWalk() = default;

const StanceReference& HeelToToeWalk::reference(Foot foot) const {
  return *references_[foot == Foot::kLeft ? 0 : 1];
}

double HeelToToeWalk::duration_s() const {
  return footsteps_.back().takeoff_s;
}

std::optional<StanceTarget> HeelToToeWalk::target(const Footstep& step, double t) const {
  const WalkParams& p = params_;
  if (t < step.land_s || t > step.takeoff_s) {
    return std::nullopt;
  }
  const double since_land = t - step.land_s;
  const double until_off = step.takeoff_s - t;
  const double share = std::min(smoothstep5(since_land / p.double_support_s),
                                smoothstep5(until_off / p.double_support_s));
  if (share < p.min_force_ratio) {
    return std::nullopt;
  }
  const double s = since_land / (step.takeoff_s - step.land_s);  // 0 .. 1 over the stance
  const double load = share * p.body_mass_kg * p.gravity_mps2;
  const Eigen::Rotation2Dd yaw(step.yaw_rad);
  const Eigen::Vector2d fore_aft =
      yaw * Eigen::Vector2d(p.fore_aft_force_ratio * load * (2 * s - 1), 0);
  StanceTarget out;
  out.force_N = Eigen::Vector3d(fore_aft.x(), fore_aft.y(), load);
  out.zmp_m =
      step.position_m +
      yaw * Eigen::Vector2d(p.zmp_heel_m + (p.zmp_toe_m - p.zmp_heel_m) * smoothstep5(s), 0);
  return out;
}

SwingTrajectory::SwingTrajectory(const AnkleState& a, const AnkleState& b, double duration_s,
                                 double clearance_m)
    : duration_s_(duration_s) {
  const auto finite = [](const AnkleState& s) {
    return s.position_m.allFinite() && s.velocity_mps.allFinite() &&
           s.acceleration_mps2.allFinite() && s.rpy_rad.allFinite() &&
           s.rpy_rate_rad_s.allFinite() && s.rpy_acceleration_rad_s2.allFinite();
  };
  if (!(duration_s > 0) || !std::isfinite(duration_s) || !(clearance_m >= 0) || !finite(a) ||
      !finite(b)) {
    throw SoleError("swing: need a positive duration, a clearance >= 0 and finite states");
  }
  xy_.configure({a.position_m.head<2>(), a.velocity_mps.head<2>(), a.acceleration_mps2.head<2>()},
                {b.position_m.head<2>(), b.velocity_mps.head<2>(), b.acceleration_mps2.head<2>()},
                duration_s);
  angles_.configure({a.rpy_rad, a.rpy_rate_rad_s, a.rpy_acceleration_rad_s2},
                    {b.rpy_rad, b.rpy_rate_rad_s, b.rpy_acceleration_rad_s2}, duration_s);
  apex_m_ = std::max(a.position_m.z(), b.position_m.z()) + clearance_m;
  using V1 = Eigen::Matrix<double, 1, 1>;
  const BoundaryState<double, 1> apex{V1(apex_m_), V1::Zero(), V1::Zero()};
  rise_.configure({V1(a.position_m.z()), V1(a.velocity_mps.z()), V1(a.acceleration_mps2.z())}, apex,
                  0.5 * duration_s);
  fall_.configure(apex, {V1(b.position_m.z()), V1(b.velocity_mps.z()), V1(b.acceleration_mps2.z())},
                  0.5 * duration_s);
}

AnkleState SwingTrajectory::at(double t) const {
  t = std::clamp(t, 0.0, duration_s_);
  AnkleState s;
  const auto xy = xy_.sample(t);
  const auto angles = angles_.sample(t);
  const auto z = t <= 0.5 * duration_s_ ? rise_.sample(t) : fall_.sample(t - 0.5 * duration_s_);
  s.position_m << xy.position_m, z.position_m(0);
  s.velocity_mps << xy.velocity_mps, z.velocity_mps(0);
  s.acceleration_mps2 << xy.acceleration_mps2, z.acceleration_mps2(0);
  s.rpy_rad = angles.position_m;
  s.rpy_rate_rad_s = angles.velocity_mps;
  s.rpy_acceleration_rad_s2 = angles.acceleration_mps2;
  return s;
}

}  // namespace plantar::sole
