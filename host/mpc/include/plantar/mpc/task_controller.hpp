// Task-space QP controller (seed 002 Alg. 1 line 6, "solve multi-task QP-controller"): each
// cycle one QP over the joint accelerations,
//
//   min  1/2 (J_1 q_ddot + (J_dot q_dot)_1 - a_n)^2 + 1/2 w |q_ddot - q_ddot_posture|^2
//   s.t. J_2..6 q_ddot + (J_dot q_dot)_2..6 = a_2..6                       (equalities)
//        |q_ddot| <= m qdd_max,  |q_dot + dt q_ddot| <= m qd_max          (bounds)
//        |M q_ddot + h + f J_1^T| <= m tau_max                            (rows)
//
// The motion across the normal and in orientation is exact (as the contact-space bounds
// assume, eq. 2), so a saturated normal deceleration reaches the bounds' extreme points. If
// that QP is infeasible, a soft one puts every task direction in the cost instead.
//
// then tau = M q_ddot + h + f J_1^T (f: the measured contact force, pushing back along -n).
// m = limit_margin < 1 keeps the limits with a little room for the dynamics between samples;
// the acceleration bounds also shrink by |M^-1 J_1^T| force_uncertainty_N (a light wrist joint
// reacts to a 1 N force error with ~1.6 rad/s^2 on the Panda).
// The task: along the contact normal n, track a velocity (a = k_v (v_ref - v)); across it and
// in orientation, hold a target pose (PD); a posture task resolves the redundancy. When the
// limits cannot all be met (e.g. a large external force), the torque rows are dropped, the
// torques clamped to +-tau_max and the command flagged saturated (any fallback is flagged).
#pragma once

#include <plantar/mpc/contact_bounds.hpp>
#include <plantar/qp/solver.hpp>

namespace plantar::mpc {

struct TaskGains {
  double normal_velocity_gain_per_s = 30.0;
  double lateral_kp_per_s2 = 400.0;
  double lateral_kd_per_s = 40.0;
  double rotation_kp_per_s2 = 400.0;
  double rotation_kd_per_s = 40.0;
  double posture_kp_per_s2 = 25.0;
  double posture_kd_per_s = 10.0;
  double posture_weight = 1e-2;
  double limit_margin = 0.98;
  // Largest error of the contact force the torques compensate (model vs. reality) [N]: the
  // acceleration bounds shrink by |M^-1 J_1^T| times it, so that the arm's true accelerations
  // stay within the limits as long as the force error does.
  double force_uncertainty_N = 2.0;
};

struct TaskReference {
  double normal_velocity_mps = 0.0;  // along n (> 0: into the material)
  Pose3<double> hold;                // target position across n and orientation
  Vector7 posture = Vector7::Zero();
};

struct TaskCommand {
  Vector7 tau = Vector7::Zero();
  Vector7 qdd = Vector7::Zero();
  bool saturated = false;
  qp::Status qp_status = qp::Status::kOptimal;
};

class TaskSpaceController {
 public:
  TaskSpaceController(const JointLimits<double, 7>& limits, const TaskGains& gains, double dt_s);

  // state: M, h, J, J_dot q_dot, n at (q, qd); tool: the tool pose at q.
  const TaskCommand& compute(const ArmState& state, const Pose3<double>& tool, const Vector7& q,
                             const Vector7& qd, double contact_force_N, const TaskReference& ref);

 private:
  Vector6 task_acceleration(const ArmState& s, const Pose3<double>& tool, const Vector7& qd,
                            const TaskReference& ref) const;
  void joint_bounds(const Vector7& qd, const Vector7& force_sensitivity, qp::Problem& p) const;
  void torque_rows(qp::Problem& p, const Matrix7& M, const Vector7& offset, bool enforce) const;

  JointLimits<double, 7> limits_;
  TaskGains gains_;
  double dt_s_;
  qp::Solver strict_;  // motion across n and orientation as equalities
  qp::Problem strict_problem_;
  std::vector<qp::ConstraintId> strict_warm_;
  qp::Solver soft_;  // every task direction in the cost (fallback)
  qp::Problem soft_problem_;
  TaskCommand command_;
};

}  // namespace plantar::mpc
