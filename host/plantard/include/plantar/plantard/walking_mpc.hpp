// Seed 003's single-rigid-body walking MPC (host/gait srb_mpc.hpp) as plantard schedules it: the
// latest BodyState (rt/plantar/body_state) is planned for at most [walking_mpc] rate_hz times a
// second, towards a standing reference, and the plan goes out on rt/plantar/walking_plan.
//
// Standing reference, in the "stance" frame (origin on the ground midway between the ankles, x
// forward, y left, z up): the ankles at (0, +-gait.step_width_m / 2, 0), the COM at
// (0, 0, robot.com_height_m), level, at rest; every knot of the horizon wants it. A foot is in
// stance over the whole horizon unless its latest StanceReference says it is in the air (no
// gait-plan preview: the daemon does not know when a swing ends).
//
// Bad input never reaches the published numbers as NaN: a non-finite state or an orientation
// quaternion not of unit norm (1 % tolerance) is given to the MPC as a non-finite state, whose
// fallback (kBadInput: the last feasible forces of the feet in stance held) is then the plan.
// The MPC's state is unaffected by a failed step (SrbMpc's guarantee).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plantar/gait/config.hpp"
#include "plantar/gait/srb_mpc.hpp"

namespace plantar::plantard {

struct BodyInput {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body in the frame
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_rad_s = Eigen::Vector3d::Zero();  // frame axes
  double time_s = 0;                                      // the BodyState's stamp
};

struct WalkingPlanOutput {
  gait::MpcStatus status = gait::MpcStatus::kNoStance;
  std::array<bool, 2> stance{true, true};     // left, right (first knot)
  std::array<AnkleWrench<double>, 2> wrench;  // ground on the foot, first knot
  Eigen::Vector3d com_reference_m = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> com_trajectory_m;  // predicted COM, knots 1..N
  double knot_dt_s = 0;
  int qp_iterations = 0;
  double solve_time_s = 0;  // wall time of SrbMpc::solve
  double time_s = 0;        // the input's stamp
};

class WalkingMpcTracker {
 public:
  WalkingMpcTracker(const gait::GaitFile& gait, double rate_hz);

  void set_body(const BodyInput& input);
  void set_stance(LegSide side, bool in_stance);
  // The plan due at now_s (one per new BodyState, at most rate_hz), if any.
  std::optional<WalkingPlanOutput> step(double now_s);

  // What step() gives the MPC (public for tests: the same numbers through another path).
  SrbState<double> state_of(const BodyInput& input) const;
  std::vector<gait::MpcKnot> standing_knots(const BodyInput& input) const;
  const gait::SrbMpc& mpc() const { return mpc_; }

 private:
  gait::GaitFile gait_;
  gait::SrbMpc mpc_;
  double period_s_;
  std::array<bool, 2> stance_{true, true};
  std::optional<BodyInput> pending_;
  double next_s_ = 0;
};

}  // namespace plantar::plantard
