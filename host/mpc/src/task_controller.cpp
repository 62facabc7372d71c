#include <plantar/mpc/task_controller.hpp>

#include <algorithm>

#include <Eigen/Cholesky>
#include <stdexcept>

namespace plantar::mpc {

TaskSpaceController::TaskSpaceController(const JointLimits<double, 7>& limits,
                                         const TaskGains& gains, double dt_s)
    : limits_(limits),
      gains_(gains),
      dt_s_(dt_s),
      strict_({7, 5, 7}),
      strict_problem_(qp::make_problem({7, 5, 7})),
      soft_({7, 0, 7}),
      soft_problem_(qp::make_problem({7, 0, 7})) {
  if (!(dt_s > 0) || !(gains.limit_margin > 0 && gains.limit_margin <= 1) ||
      !(gains.posture_weight > 0) || !(gains.force_uncertainty_N >= 0)) {
    throw std::invalid_argument("TaskSpaceController: need dt > 0, 0 < margin <= 1, w > 0");
  }
  strict_warm_.reserve(7);
}

Vector6 TaskSpaceController::task_acceleration(const ArmState& s, const Pose3<double>& tool,
                                               const Vector7& qd, const TaskReference& ref) const {
  const Eigen::Vector3d n = s.normal.normalized();
  const Vector6 twist = s.J * qd;
  const Eigen::Vector3d v = twist.head<3>();
  const Eigen::Vector3d w = twist.tail<3>();
  const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - n * n.transpose();
  const Eigen::Vector3d position_error = across * (ref.hold.translation() - tool.translation());
  const Eigen::AngleAxisd rotation_error(ref.hold.linear() * tool.linear().transpose());
  const double along = gains_.normal_velocity_gain_per_s * (ref.normal_velocity_mps - n.dot(v));
  Vector6 a;
  a.head<3>() = n * along +
                across * (gains_.lateral_kp_per_s2 * position_error - gains_.lateral_kd_per_s * v);
  a.tail<3>() = gains_.rotation_kp_per_s2 * rotation_error.angle() * rotation_error.axis() -
                gains_.rotation_kd_per_s * w;
  return a;
}

// |q_ddot| <= m qdd_max and |q_dot + dt q_ddot| <= m qd_max. A joint already faster than its
// limit gets the strongest deceleration allowed (the box never comes out empty).
void TaskSpaceController::joint_bounds(const Vector7& qd, const Vector7& force_sensitivity,
                                       qp::Problem& p) const {
  const double m = gains_.limit_margin;
  for (int i = 0; i < 7; ++i) {
    // Never below a tenth of the limit: the arm must still be able to brake.
    const double a_max =
        std::max(0.1 * limits_.qdd_max_rad_s2(i),
                 m * limits_.qdd_max_rad_s2(i) - force_sensitivity(i) * gains_.force_uncertainty_N);
    const double v_max = m * limits_.qd_max_rad_s(i);
    double lo = std::max(-a_max, (-v_max - qd(i)) / dt_s_);
    double hi = std::min(a_max, (v_max - qd(i)) / dt_s_);
    if (lo > hi) {
      if (qd(i) > 0) {
        lo = hi = -a_max;
      } else {
        lo = hi = a_max;
      }
    }
    p.x_lower[i] = lo;
    p.x_upper[i] = hi;
  }
}

// Torque rows |M q_ddot + offset| <= m tau_max (or none).
void TaskSpaceController::torque_rows(qp::Problem& p, const Matrix7& M, const Vector7& offset,
                                      bool enforce) const {
  const Vector7 tau_max = gains_.limit_margin * limits_.tau_max_Nm;
  p.A = M;
  if (enforce) {
    p.lower = -tau_max - offset;
    p.upper = tau_max - offset;
  } else {
    p.lower.setConstant(-qp::kInf);
    p.upper.setConstant(qp::kInf);
  }
}

const TaskCommand& TaskSpaceController::compute(const ArmState& s, const Pose3<double>& tool,
                                                const Vector7& q, const Vector7& qd,
                                                double contact_force_N, const TaskReference& ref) {
  const Eigen::Vector3d n = s.normal.normalized();
  const Eigen::Vector3d t1 = n.unitOrthogonal();
  const Eigen::Vector3d t2 = n.cross(t1);
  const auto jv = s.J.topRows<3>();
  const Eigen::Matrix<double, 1, 7> j1 = n.transpose() * jv;
  const Vector6 a_task = task_acceleration(s, tool, qd, ref);
  const Vector7 qdd_posture =
      gains_.posture_kp_per_s2 * (ref.posture - q) - gains_.posture_kd_per_s * qd;
  const double w = gains_.posture_weight;
  const Vector7 sensitivity = s.M.llt().solve(j1.transpose()).cwiseAbs();
  const Vector7 offset = s.h + contact_force_N * j1.transpose();

  // Strict: across n and in orientation as equalities (what the contact-space bounds assume),
  // along n and the posture in the cost.
  qp::Problem& p = strict_problem_;
  joint_bounds(qd, sensitivity, p);
  p.A_eq << t1.transpose() * jv, t2.transpose() * jv, s.J.bottomRows<3>();
  p.b_eq << t1.dot(a_task.head<3>() - s.jdot_qdot.head<3>()),
      t2.dot(a_task.head<3>() - s.jdot_qdot.head<3>()), a_task.tail<3>() - s.jdot_qdot.tail<3>();
  const double a_normal = n.dot(a_task.head<3>() - s.jdot_qdot.head<3>());
  p.g = -j1.transpose() * a_normal - w * qdd_posture;
  torque_rows(p, s.M, offset, true);
  strict_.set_hessian(j1.transpose() * j1 + w * Matrix7::Identity());
  qp::SolveReport rep = strict_.solve(p, strict_warm_);
  const qp::Vector* qdd = &strict_.x();
  command_.saturated = false;
  if (rep.status == qp::Status::kOptimal) {
    strict_warm_.assign(strict_.active_set().begin(), strict_.active_set().end());
  } else {
    // Soft: every task direction in the cost; first with the torque limits, then without them
    // (torques clamped afterwards).
    qp::Problem& sp = soft_problem_;
    joint_bounds(qd, sensitivity, sp);
    sp.g = s.J.transpose() * (s.jdot_qdot - a_task) - w * qdd_posture;
    soft_.set_hessian(s.J.transpose() * s.J + w * Matrix7::Identity());
    torque_rows(sp, s.M, offset, true);
    rep = soft_.solve(sp);
    if (rep.status != qp::Status::kOptimal) {
      torque_rows(sp, s.M, offset, false);
      rep = soft_.solve(sp);
    }
    qdd = &soft_.x();
    command_.saturated = true;
  }
  command_.qp_status = rep.status;
  command_.qdd = *qdd;
  command_.tau = s.M * command_.qdd + offset;
  command_.tau = command_.tau.cwiseMax(-limits_.tau_max_Nm).cwiseMin(limits_.tau_max_Nm);
  return command_;
}

}  // namespace plantar::mpc
