#include "plantar/gait/controller.hpp"

#include <Eigen/LU>

namespace plantar::gait {
namespace {

constexpr std::array<LegSide, 2> kSides{LegSide::kLeft, LegSide::kRight};

bool finite(const RobotMeasurement& m) {
  return std::isfinite(m.t_s) && m.com_m.allFinite() && m.com_velocity_mps.allFinite() &&
         m.rotation.allFinite() && m.omega_world_rad_s.allFinite() && m.q_rad[0].allFinite() &&
         m.q_rad[1].allFinite() && m.qd_rad_s[0].allFinite() && m.qd_rad_s[1].allFinite() &&
         m.foot_m[0].allFinite() && m.foot_m[1].allFinite();
}

}  // namespace

const char* to_string(StanceMode mode) {
  return mode == StanceMode::kMpc ? "MPC" : "VMC";
}

WalkingController::WalkingController(const GaitPlan& plan, const ControllerParams& params)
    : plan_(plan),
      params_(params),
      legs_(plan.robot().leg),
      mpc_(params.mpc, plan.robot()),
      vmc_(params.vmc, plan.robot()) {}

std::vector<MpcKnot> WalkingController::mpc_knots(
    const RobotMeasurement& m, const std::array<bool, 2>& stance,
    const std::array<Eigen::Vector3d, 2>& axes) const {
  const MpcParams& p = params_.mpc;
  const double dt = p.horizon_s / p.knots;
  std::vector<MpcKnot> knots(static_cast<std::size_t>(p.knots));
  std::array<const Footstep*, 2> now{};
  for (const LegSide side : kSides) {
    now[static_cast<std::size_t>(leg_index(side))] = plan_.stance(side, m.t_s);
  }
  for (int i = 0; i < p.knots; ++i) {
    MpcKnot& k = knots[static_cast<std::size_t>(i)];
    const double t0 = m.t_s + i * dt;
    const double mid = t0 + 0.5 * dt;
    k.dt_s = dt;
    for (const LegSide side : kSides) {
      const auto s = static_cast<std::size_t>(leg_index(side));
      MpcFoot& f = k.feet[s];
      if (i == 0) {
        f.stance = stance[s];
        f.position_m = m.foot_m[s];
        f.ankle_axis_world = axes[s];
        continue;
      }
      const Footstep* planned = plan_.stance(side, mid);
      f.stance = planned != nullptr;
      if (planned == nullptr) {
        continue;
      }
      const bool same = stance[s] && (planned == now[s] || now[s] == nullptr);
      f.position_m =
          same ? m.foot_m[s] : Eigen::Vector3d(planned->xy_m.x(), planned->xy_m.y(), 0.0);
      f.ankle_axis_world = same ? axes[s] : Eigen::Vector3d::UnitY();
    }
    const ComReference start = plan_.com(t0);
    const ComReference end = plan_.com(t0 + dt);
    k.com_for_lever_m = i == 0 ? m.com_m : start.position_m;
    k.reference.setZero();
    k.reference.segment<3>(srb::kPos) = end.position_m;
    k.reference.segment<3>(srb::kVel) = end.velocity_mps;
    k.reference(srb::kGravity) = plan_.robot().gravity_mps2;
  }
  return knots;
}

Eigen::Vector4d WalkingController::swing_torques(LegSide side, const RobotMeasurement& m,
                                                 ControlCommand& cmd) {
  const auto s = static_cast<std::size_t>(leg_index(side));
  const SwingPdParams& g = params_.swing;
  const TrajectorySample<double, 3> d = swing_[s].sample(m.t_s - swing_start_s_[s]);
  const Eigen::Matrix3d rt = m.rotation.transpose();
  const Eigen::Vector3d omega_b = rt * m.omega_world_rad_s;
  Eigen::Vector3d target_b = rt * (d.position_m - m.com_m);
  // Unreachable: aim at the closest reachable point (analytic IK's projection).
  const Leg4AnalyticIk<double> ik = legs_.ik(side, target_b, KneeBranch::kPositive);
  cmd.swing_ik[s] = ik.status;
  if (ik.status == Leg4IkStatus::kUnreachable) {
    target_b = legs_.foot_position(side, ik.q_rad);
  }
  cmd.swing_target_m[s] = m.com_m + m.rotation * target_b;
  const Eigen::Vector3d vel_target_b =
      rt * (d.velocity_mps - m.com_velocity_mps) - omega_b.cross(target_b);
  const Eigen::Vector4d& q = m.q_rad[s];
  const Eigen::Vector4d& qd = m.qd_rad_s[s];
  const Eigen::Matrix<double, 3, 4> j = legs_.jacobian(side, q).topRows<3>();
  const Eigen::Vector3d foot_b = legs_.foot_position(side, q);
  const Eigen::Vector3d force = g.kp_N_per_m.cwiseProduct(target_b - foot_b) +
                                g.kd_Ns_per_m.cwiseProduct(vel_target_b - j * qd);
  Eigen::Vector4d tau = j.transpose() * force;
  const Eigen::Matrix3d j3 = j.leftCols<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(j3);
  if (lu.rank() == 3) {  // the actuators' inertia along the curve
    tau.head<3>() += plan_.robot().joint_armature_kgm2 * lu.solve(rt * d.acceleration_mps2);
  }
  const double ankle_target = -q(1) - q(2);
  tau(3) = g.ankle_kp_Nm_per_rad * (ankle_target - q(3)) - g.ankle_kd_Nms_per_rad * qd(3);
  return tau;
}

ControlCommand WalkingController::step(const RobotMeasurement& m) {
  ControlCommand cmd;
  cmd.phase = plan_.phase(m.t_s);
  cmd.reference = plan_.com(m.t_s);
  if (!finite(m)) {
    const std::vector<MpcKnot> none;
    const MpcSolution& sol = mpc_.solve(SrbState<double>::Constant(NAN), none);
    cmd.mpc_status = sol.status;
    return cmd;  // zero torques: nothing trustworthy to act on
  }
  std::array<Eigen::Vector3d, 2> axes;
  for (const LegSide side : kSides) {
    const auto s = static_cast<std::size_t>(leg_index(side));
    axes[s] = m.rotation * legs_.ankle_axis(side, m.q_rad[s]);
    const std::optional<SwingPhase> sw = plan_.swing(side, m.t_s);
    if (m.contact[s] && sw && swing_lift_s_[s] != sw->lift_s) {  // time to lift
      cmd.lift[s] = true;
      swing_lift_s_[s] = sw->lift_s;
      swing_start_s_[s] = m.t_s;
      const Eigen::Vector3d land(sw->to->xy_m.x(), sw->to->xy_m.y(),
                                 -plan_.gait().swing_end_depth_m);
      swing_[s].configure(m.foot_m[s], land, plan_.gait().step_height_m,
                          std::max(sw->land_s - m.t_s, 0.05));
    }
    cmd.stance[s] = m.contact[s] && !cmd.lift[s];
  }
  const SrbState<double> x = srb_state(m.com_m, m.rotation, m.omega_world_rad_s, m.com_velocity_mps,
                                       plan_.robot().gravity_mps2);
  if (params_.mode == StanceMode::kMpc) {
    const std::vector<MpcKnot> knots = mpc_knots(m, cmd.stance, axes);
    const MpcSolution& sol = mpc_.solve(x, knots);
    cmd.mpc_status = sol.status;
    cmd.wrench_world = sol.wrench;
  } else {
    std::array<MpcFoot, 2> feet;
    for (std::size_t s = 0; s < 2; ++s) {
      feet[s] = {cmd.stance[s], m.foot_m[s], axes[s]};
    }
    cmd.wrench_world = vmc_.wrenches(x, cmd.reference, feet);
  }
  const Eigen::Matrix3d rt = m.rotation.transpose();
  for (const LegSide side : kSides) {
    const auto s = static_cast<std::size_t>(leg_index(side));
    if (cmd.stance[s]) {
      AnkleWrench<double> body;
      body.force_N = rt * cmd.wrench_world[s].force_N;
      body.ankle_moment_Nm = cmd.wrench_world[s].ankle_moment_Nm;
      cmd.tau_Nm[s] = legs_.stance_torques(side, m.q_rad[s], body);
    } else if (swing_[s].valid()) {
      cmd.wrench_world[s] = AnkleWrench<double>{};
      cmd.tau_Nm[s] = swing_torques(side, m, cmd);
    }
  }
  return cmd;
}

}  // namespace plantar::gait
