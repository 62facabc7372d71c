#include "plantar/plantard/walking_mpc.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace plantar::plantard {
namespace {

constexpr double kQuaternionNormTolerance = 0.01;

bool usable(const BodyInput& in) {
  const double norm = in.orientation.coeffs().norm();
  return in.com_m.allFinite() && in.velocity_mps.allFinite() && in.omega_rad_s.allFinite() &&
         std::isfinite(norm) && std::abs(norm - 1.0) <= kQuaternionNormTolerance;
}

}  // namespace

WalkingMpcTracker::WalkingMpcTracker(const gait::GaitFile& gait, double rate_hz)
    : gait_(gait), mpc_(gait.mpc, gait.robot), period_s_(1.0 / rate_hz) {}

void WalkingMpcTracker::set_body(const BodyInput& input) {
  pending_ = input;
}

void WalkingMpcTracker::set_stance(LegSide side, bool in_stance) {
  stance_[static_cast<std::size_t>(leg_index(side))] = in_stance;
}

SrbState<double> WalkingMpcTracker::state_of(const BodyInput& in) const {
  if (!usable(in)) {
    SrbState<double> bad;
    bad.setConstant(std::numeric_limits<double>::quiet_NaN());
    return bad;  // SrbMpc: kBadInput, last feasible forces held
  }
  return gait::srb_state(in.com_m, in.orientation.normalized().toRotationMatrix(), in.omega_rad_s,
                         in.velocity_mps, gait_.robot.gravity_mps2);
}

std::vector<gait::MpcKnot> WalkingMpcTracker::standing_knots(const BodyInput& in) const {
  const int n = gait_.mpc.knots;
  const Eigen::Vector3d com_ref(0, 0, gait_.robot.com_height_m);
  const double half_width_m = 0.5 * gait_.gait.step_width_m;
  std::vector<gait::MpcKnot> knots(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    gait::MpcKnot& k = knots[static_cast<std::size_t>(i)];
    k.dt_s = gait_.mpc.horizon_s / n;
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      const auto s = static_cast<std::size_t>(leg_index(side));
      k.feet[s].stance = stance_[s];
      k.feet[s].position_m = {0, side == LegSide::kLeft ? half_width_m : -half_width_m, 0};
      k.feet[s].ankle_axis_world = Eigen::Vector3d::UnitY();
    }
    k.reference.setZero();
    k.reference.segment<3>(srb::kPos) = com_ref;
    k.reference(srb::kGravity) = gait_.robot.gravity_mps2;
    // The lever arms of the first knot from the measured COM, later ones from the reference (as
    // gait::WalkingController); a non-finite COM is caught by state_of.
    k.com_for_lever_m = i == 0 && in.com_m.allFinite() ? in.com_m : com_ref;
  }
  return knots;
}

std::optional<WalkingPlanOutput> WalkingMpcTracker::step(double now_s) {
  if (!pending_ || now_s < next_s_) return std::nullopt;
  const BodyInput in = *pending_;
  pending_.reset();
  next_s_ = now_s + period_s_;
  const SrbState<double> x0 = state_of(in);
  const std::vector<gait::MpcKnot> knots = standing_knots(in);
  const auto start = std::chrono::steady_clock::now();
  const gait::MpcSolution& sol = mpc_.solve(x0, knots);
  WalkingPlanOutput out;
  out.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.status = sol.status;
  out.stance = stance_;
  out.wrench = sol.wrench;
  out.com_reference_m = knots.front().reference.segment<3>(srb::kPos);
  out.knot_dt_s = knots.front().dt_s;
  out.qp_iterations = sol.report.iterations;
  out.time_s = in.time_s;
  // The prediction only when solved: a fallback's prediction is not a plan.
  if (!gait::is_fallback(sol.status)) {
    for (const SrbState<double>& x : sol.predicted) {
      out.com_trajectory_m.push_back(x.segment<3>(srb::kPos));
    }
  }
  return out;
}

}  // namespace plantar::plantard
