// The walking controller of seed 003 §4: a state machine on the gait plan (initial double
// support, single/double support, stopping) with the contact sensors as triggers (an early
// touch-down starts the stance, a late one keeps the swing foot pressing down), the stance feet
// under the SRB MPC (or the VMC baseline), tau = -J^T w (biped.hpp), and the swing foot under
// Cartesian PD (seed §4.2) along the 6th-order Bezier (bezier.hpp) to the planned footstep:
//   F_swing = K_P (p_d - p) + K_D (v_d - v) (+ the actuators' inertia times the curve's
//   acceleration), tau = J^T F_swing.
// An unreachable swing target is moved to the closest reachable point (typed IK status).
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

#include "plantar/common/bezier.hpp"
#include "plantar/common/biped.hpp"
#include "plantar/gait/params.hpp"
#include "plantar/gait/plan.hpp"
#include "plantar/gait/srb_mpc.hpp"
#include "plantar/gait/vmc.hpp"

namespace plantar::gait {

enum class StanceMode { kMpc, kVmc };
const char* to_string(StanceMode mode);

struct ControllerParams {
  StanceMode mode = StanceMode::kMpc;
  SwingPdParams swing;
  VmcParams vmc;
  MpcParams mpc;
};

struct RobotMeasurement {
  double t_s = 0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // body in world
  Eigen::Vector3d omega_world_rad_s = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector4d, 2> q_rad{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  std::array<Eigen::Vector4d, 2> qd_rad_s{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  std::array<bool, 2> contact{true, true};
  std::array<Eigen::Vector3d, 2> foot_m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

struct ControlCommand {
  std::array<Eigen::Vector4d, 2> tau_Nm{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  std::array<bool, 2> lift{false, false};  // release this foot now (start of its swing)
  std::array<bool, 2> stance{false, false};
  std::array<AnkleWrench<double>, 2> wrench_world;  // wanted from the ground (stance feet)
  std::array<Eigen::Vector3d, 2> swing_target_m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Leg4IkStatus, 2> swing_ik{Leg4IkStatus::kOk, Leg4IkStatus::kOk};
  MpcStatus mpc_status = MpcStatus::kNoStance;
  GaitPhase phase = GaitPhase::kInitialDoubleSupport;
  ComReference reference;
};

class WalkingController {
 public:
  // The plan must outlive the controller.
  WalkingController(const GaitPlan& plan, const ControllerParams& params);

  // One control period. Non-finite measurements give the MPC's safe fallback (kBadInput).
  ControlCommand step(const RobotMeasurement& m);
  const SrbMpc& mpc() const { return mpc_; }

  // The MPC's knots at time t (public for the benchmark and tests).
  std::vector<MpcKnot> mpc_knots(const RobotMeasurement& m, const std::array<bool, 2>& stance,
                                 const std::array<Eigen::Vector3d, 2>& axes) const;

 private:
  Eigen::Vector4d swing_torques(LegSide side, const RobotMeasurement& m, ControlCommand& cmd);

  const GaitPlan& plan_;
  ControllerParams params_;
  BipedLegs<double> legs_;
  SrbMpc mpc_;
  Vmc vmc_;
  std::array<SwingBezier6<double>, 2> swing_;
  std::array<double, 2> swing_lift_s_{-1.0, -1.0};  // lift time of the swing already started
  std::array<double, 2> swing_start_s_{0.0, 0.0};
};

}  // namespace plantar::gait
