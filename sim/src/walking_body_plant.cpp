#include "plantar/sim/walking_body_plant.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sundials_check.hpp"

namespace plantar::sim {
namespace {

// State: COM p (3), v (3), orientation quaternion (w, x, y, z), body rate (3), then per leg
// the joint angles (4) and rates (4), left then right.
constexpr sunindextype kP = 0;
constexpr sunindextype kV = 3;
constexpr sunindextype kQuat = 6;
constexpr sunindextype kW = 10;
constexpr sunindextype kLegs = 13;
constexpr sunindextype kStateSize = 29;
constexpr int kRoots = 2;

constexpr sunindextype leg_offset(LegSide side) {
  return kLegs + 8 * leg_index(side);
}

Eigen::Quaterniond quaternion_of(const double* y) {
  Eigen::Quaterniond q(y[kQuat], y[kQuat + 1], y[kQuat + 2], y[kQuat + 3]);
  return q.normalized();
}

constexpr std::array<LegSide, 2> kSides{LegSide::kLeft, LegSide::kRight};

}  // namespace

struct WalkingBodyPlant::Solver {
  SUNContext context{};
  N_Vector y{}, abstol{};
  SUNMatrix jacobian{};
  SUNLinearSolver linear_solver{};
  void* cvode{};

  ~Solver() {
    CVodeFree(&cvode);
    SUNLinSolFree(linear_solver);
    SUNMatDestroy(jacobian);
    N_VDestroy(abstol);
    N_VDestroy(y);
    SUNContext_Free(&context);
  }

  static int rhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user) {
    static_cast<const WalkingBodyPlant*>(user)->derivatives(N_VGetArrayPointer(y),
                                                            N_VGetArrayPointer(ydot), nullptr);
    return 0;
  }
  static int root(sunrealtype /*t*/, N_Vector y, sunrealtype* g, void* user) {
    static_cast<const WalkingBodyPlant*>(user)->roots(N_VGetArrayPointer(y), g);
    return 0;
  }
};

// Per-evaluation results that the accessors report.
struct WalkingBodyPlant::Eval {
  std::array<FootContactReport, 2> contact;
};

WalkingBodyPlant::WalkingBodyPlant(const WalkingBodyParams& params, const WalkingBodyState& initial,
                                   const std::array<Eigen::Vector3d, 2>& feet_m)
    : params_(params), legs_(params.leg), inertia_(params.inertia_diag_kgm2.asDiagonal()) {
  if (!(params.mass_kg > 0) || !(params.inertia_diag_kgm2.minCoeff() > 0) ||
      !(params.friction_coefficient > 0) || !(params.joint_armature_kgm2 > 0) ||
      !(params.foot_heel_m >= 0) || !(params.foot_toe_m >= 0) ||
      !std::isfinite(params.gravity_mps2) || !initial.com_m.allFinite() ||
      !initial.com_velocity_mps.allFinite() || !initial.omega_body_rad_s.allFinite() ||
      !initial.orientation.coeffs().allFinite() || !feet_m[0].allFinite() ||
      !feet_m[1].allFinite()) {
    throw std::invalid_argument("WalkingBodyPlant: bad parameters or non-finite initial state");
  }
  solver_ = std::make_unique<Solver>();
  Solver& sv = *solver_;
  create_state_vectors(kStateSize, sv.context, sv.y, sv.abstol);
  double* y = N_VGetArrayPointer(sv.y);
  double* atol = N_VGetArrayPointer(sv.abstol);
  const Eigen::Quaterniond q0 = initial.orientation.normalized();
  for (int i = 0; i < 3; ++i) {
    y[kP + i] = initial.com_m(i);
    y[kV + i] = initial.com_velocity_mps(i);
    y[kW + i] = initial.omega_body_rad_s(i);
  }
  y[kQuat] = q0.w();
  y[kQuat + 1] = q0.x();
  y[kQuat + 2] = q0.y();
  y[kQuat + 3] = q0.z();
  for (sunindextype i = 0; i < kStateSize; ++i) {
    atol[i] = 1e-9;
  }
  for (const LegSide side : kSides) {
    pinned_m_[static_cast<std::size_t>(side)] = {feet_m[static_cast<std::size_t>(side)].x(),
                                                 feet_m[static_cast<std::size_t>(side)].y(), 0.0};
    Vec4 q, qd;
    stance_leg(y, side, q, qd);
    if (stance_wrench(y, side, q).singular) {
      throw std::invalid_argument("WalkingBodyPlant: initial foot position out of reach");
    }
  }
  sv.cvode = CVodeCreate(CV_BDF, sv.context);
  if (sv.cvode == nullptr) {
    throw std::runtime_error("CVODE: CVodeCreate failed");
  }
  check(CVodeInit(sv.cvode, &Solver::rhs, 0.0, sv.y), "CVodeInit");
  check(CVodeSVtolerances(sv.cvode, params.relative_tolerance, sv.abstol), "CVodeSVtolerances");
  check(CVodeSetUserData(sv.cvode, this), "CVodeSetUserData");
  sv.jacobian = SUNDenseMatrix(kStateSize, kStateSize, sv.context);
  sv.linear_solver = SUNLinSol_Dense(sv.y, sv.jacobian, sv.context);
  check(CVodeSetLinearSolver(sv.cvode, sv.linear_solver, sv.jacobian), "CVodeSetLinearSolver");
  check(CVodeSetMaxNumSteps(sv.cvode, 100000), "CVodeSetMaxNumSteps");
  check(CVodeRootInit(sv.cvode, kRoots, &Solver::root), "CVodeRootInit");
  int directions[kRoots] = {-1, -1};  // only the foot coming down
  check(CVodeSetRootDirection(sv.cvode, directions), "CVodeSetRootDirection");
}

WalkingBodyPlant::~WalkingBodyPlant() = default;

void WalkingBodyPlant::stance_leg(const double* y, LegSide side, Vec4& q, Vec4& qd) const {
  const Eigen::Map<const Eigen::Vector3d> p(y + kP);
  const Eigen::Map<const Eigen::Vector3d> v(y + kV);
  const Eigen::Map<const Eigen::Vector3d> w(y + kW);
  const Eigen::Matrix3d r = quaternion_of(y).toRotationMatrix();
  const Eigen::Vector3d foot_body = r.transpose() * (pinned_m_[static_cast<std::size_t>(side)] - p);
  const auto ik = legs_.ik(side, foot_body, KneeBranch::kPositive);
  q = ik.q_rad;
  // d/dt of the body-frame foot vector with the foot fixed in the world.
  const Eigen::Vector3d rate_body = -(r.transpose() * v) - w.cross(foot_body);
  const Eigen::Matrix<double, 3, 4> j = legs_.jacobian(side, q).topRows<3>();
  const Eigen::Matrix3d j3 = j.leftCols<3>();
  qd.setZero();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(j3);
  if (lu.rank() == 3) {
    qd.head<3>() = lu.solve(rate_body);
  }
  qd(3) = -qd(1) - qd(2);
}

FootContactReport WalkingBodyPlant::stance_wrench(const double* y, LegSide side,
                                                  const Vec4& q) const {
  FootContactReport c;
  c.stance = true;
  const Eigen::Matrix3d r = quaternion_of(y).toRotationMatrix();
  const Eigen::Vector3d foot_body = r.transpose() * (pinned_m_[static_cast<std::size_t>(side)] -
                                                     Eigen::Map<const Eigen::Vector3d>(y + kP));
  const Eigen::Vector3d reached = legs_.foot_position(side, q);
  AnkleWrench<double> w;
  if ((reached - foot_body).norm() > 1e-6 ||
      !legs_.stance_wrench(side, q, tau_[static_cast<std::size_t>(side)], w)) {
    c.singular = true;
    return c;
  }
  c.ankle_axis_world = r * legs_.ankle_axis(side, q);
  Eigen::Vector3d f = r * w.force_N;
  double m = w.ankle_moment_Nm;
  if (!(f.z() > 0)) {
    c.unloaded = true;
    return c;
  }
  const double tangential = f.head<2>().norm();
  const double limit = params_.friction_coefficient * f.z();
  if (tangential > limit) {
    f.head<2>() *= limit / tangential;
    c.slipped = true;
  }
  // ZMP offset along the foot: -m / f_z in [-heel, toe].
  const double m_min = -params_.foot_toe_m * f.z();
  const double m_max = params_.foot_heel_m * f.z();
  if (m < m_min || m > m_max) {
    m = std::clamp(m, m_min, m_max);
    c.tipped = true;
  }
  c.wrench_world.force_N = f;
  c.wrench_world.ankle_moment_Nm = m;
  return c;
}

void WalkingBodyPlant::derivatives(const double* y, double* dy, Eval* eval) const {
  const Eigen::Map<const Eigen::Vector3d> p(y + kP);
  const Eigen::Map<const Eigen::Vector3d> w(y + kW);
  const Eigen::Quaterniond quat = quaternion_of(y);
  const Eigen::Matrix3d r = quat.toRotationMatrix();
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const double yaw_rate = (r * w).z();
  Eigen::Vector3d force = push_N_ + Eigen::Vector3d(0, 0, -params_.mass_kg * params_.gravity_mps2);
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // world, about the COM
  for (const LegSide side : kSides) {
    const auto i = static_cast<std::size_t>(side);
    const sunindextype o = leg_offset(side);
    if (!stance_[i]) {
      for (int k = 0; k < 4; ++k) {
        dy[o + k] = y[o + 4 + k];
        dy[o + 4 + k] = (tau_[i](k) - params_.joint_damping_Nms_per_rad * y[o + 4 + k]) /
                        params_.joint_armature_kgm2;
      }
      if (eval != nullptr) {
        eval->contact[i] = FootContactReport{};
      }
      continue;
    }
    for (int k = 0; k < 8; ++k) {
      dy[o + k] = 0.0;  // unused while in stance
    }
    Vec4 q, qd;
    stance_leg(y, side, q, qd);
    const FootContactReport c = stance_wrench(y, side, q);
    const Eigen::Vector3d& f = c.wrench_world.force_N;
    force += f;
    moment += (pinned_m_[i] - p).cross(f) + c.ankle_axis_world * c.wrench_world.ankle_moment_Nm;
    const double yaw_limit =
        params_.friction_coefficient * std::max(0.0, f.z()) * params_.yaw_friction_radius_m;
    moment.z() += std::clamp(
        -params_.yaw_stiffness_Nm_per_rad * yaw - params_.yaw_damping_Nms_per_rad * yaw_rate,
        -yaw_limit, yaw_limit);
    if (eval != nullptr) {
      eval->contact[i] = c;
    }
  }
  for (int k = 0; k < 3; ++k) {
    dy[kP + k] = y[kV + k];
    dy[kV + k] = force(k) / params_.mass_kg;
  }
  const Eigen::Vector3d wd = inertia_.inverse() * (r.transpose() * moment - w.cross(inertia_ * w));
  const Eigen::Quaterniond qdot(
      0.5 * (Eigen::Quaterniond(y[kQuat], y[kQuat + 1], y[kQuat + 2], y[kQuat + 3]) *
             Eigen::Quaterniond(0.0, w.x(), w.y(), w.z()))
                .coeffs());
  dy[kQuat] = qdot.w();
  dy[kQuat + 1] = qdot.x();
  dy[kQuat + 2] = qdot.y();
  dy[kQuat + 3] = qdot.z();
  for (int k = 0; k < 3; ++k) {
    dy[kW + k] = wd(k);
  }
}

void WalkingBodyPlant::roots(const double* y, double* g) const {
  const Eigen::Map<const Eigen::Vector3d> p(y + kP);
  const Eigen::Matrix3d r = quaternion_of(y).toRotationMatrix();
  for (const LegSide side : kSides) {
    const auto i = static_cast<std::size_t>(side);
    if (stance_[i] || !armed_[i]) {
      g[i] = 1.0;
      continue;
    }
    const Vec4 q = Eigen::Map<const Vec4>(y + leg_offset(side));
    g[i] = (p + r * legs_.foot_position(side, q)).z();
  }
}

void WalkingBodyPlant::set_torques(const std::array<Vec4, 2>& tau_Nm) {
  if (!tau_Nm[0].allFinite() || !tau_Nm[1].allFinite()) {
    throw std::invalid_argument("WalkingBodyPlant::set_torques: non-finite torque");
  }
  restart_ = restart_ || tau_Nm[0] != tau_[0] || tau_Nm[1] != tau_[1];
  tau_ = tau_Nm;
}

void WalkingBodyPlant::set_push(const Eigen::Vector3d& force_N) {
  if (!force_N.allFinite()) {
    throw std::invalid_argument("WalkingBodyPlant::set_push: non-finite force");
  }
  restart_ = restart_ || force_N != push_N_;
  push_N_ = force_N;
}

void WalkingBodyPlant::lift(LegSide side) {
  const auto i = static_cast<std::size_t>(side);
  if (!stance_[i]) {
    return;
  }
  double* y = N_VGetArrayPointer(solver_->y);
  Vec4 q, qd;
  stance_leg(y, side, q, qd);
  const sunindextype o = leg_offset(side);
  for (int k = 0; k < 4; ++k) {
    y[o + k] = q(k);
    y[o + 4 + k] = qd(k);
  }
  stance_[i] = false;
  armed_[i] = false;
  restart_ = true;
}

void WalkingBodyPlant::handle_roots() {
  int flags[kRoots] = {0, 0};
  check(CVodeGetRootInfo(solver_->cvode, flags), "CVodeGetRootInfo");
  for (const LegSide side : kSides) {
    const auto i = static_cast<std::size_t>(side);
    if (flags[i] == 0 || stance_[i]) {
      continue;
    }
    const Eigen::Vector3d at = foot_position_m(side);
    pinned_m_[i] = {at.x(), at.y(), 0.0};
    stance_[i] = true;
    touchdowns_.push_back({time_s_, side, pinned_m_[i]});
  }
}

void WalkingBodyPlant::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("WalkingBodyPlant::advance: dt_s must be positive and finite");
  }
  Solver& sv = *solver_;
  const double t_end = time_s_ + dt_s;
  while (time_s_ < t_end) {
    for (const LegSide side : kSides) {  // arm touch-down once the swing foot has cleared
      const auto i = static_cast<std::size_t>(side);
      if (!stance_[i] && !armed_[i] && foot_position_m(side).z() > params_.arm_height_m) {
        armed_[i] = true;
        restart_ = true;
      }
    }
    if (restart_) {
      check(CVodeReInit(sv.cvode, time_s_, sv.y), "CVodeReInit");
      restart_ = false;
    }
    check(CVodeSetStopTime(sv.cvode, t_end), "CVodeSetStopTime");
    double t_reached = time_s_;
    const int flag = CVode(sv.cvode, t_end, sv.y, &t_reached, CV_NORMAL);
    check(flag, "CVode");
    time_s_ = t_reached;
    if (flag == CV_ROOT_RETURN) {
      handle_roots();
      restart_ = true;
    } else {
      time_s_ = t_end;
    }
  }
  double* y = N_VGetArrayPointer(sv.y);  // keep the quaternion unit length
  const Eigen::Quaterniond q = quaternion_of(y);
  y[kQuat] = q.w();
  y[kQuat + 1] = q.x();
  y[kQuat + 2] = q.y();
  y[kQuat + 3] = q.z();
  restart_ = true;
}

WalkingBodyState WalkingBodyPlant::state() const {
  const double* y = N_VGetArrayPointer(solver_->y);
  WalkingBodyState s;
  s.com_m = Eigen::Map<const Eigen::Vector3d>(y + kP);
  s.com_velocity_mps = Eigen::Map<const Eigen::Vector3d>(y + kV);
  s.orientation = quaternion_of(y);
  s.omega_body_rad_s = Eigen::Map<const Eigen::Vector3d>(y + kW);
  return s;
}

WalkingBodyPlant::Vec4 WalkingBodyPlant::q(LegSide side) const {
  const double* y = N_VGetArrayPointer(solver_->y);
  if (!stance_[static_cast<std::size_t>(side)]) {
    return Eigen::Map<const Vec4>(y + leg_offset(side));
  }
  Vec4 q, qd;
  stance_leg(y, side, q, qd);
  return q;
}

WalkingBodyPlant::Vec4 WalkingBodyPlant::qd(LegSide side) const {
  const double* y = N_VGetArrayPointer(solver_->y);
  if (!stance_[static_cast<std::size_t>(side)]) {
    return Eigen::Map<const Vec4>(y + leg_offset(side) + 4);
  }
  Vec4 q, qd;
  stance_leg(y, side, q, qd);
  return qd;
}

Eigen::Vector3d WalkingBodyPlant::foot_position_m(LegSide side) const {
  if (stance_[static_cast<std::size_t>(side)]) {
    return pinned_m_[static_cast<std::size_t>(side)];
  }
  const WalkingBodyState s = state();
  return body_to_world<double>(s.com_m, s.orientation.toRotationMatrix(),
                               legs_.foot_position(side, q(side)));
}

FootContactReport WalkingBodyPlant::contact_report(LegSide side) const {
  Eval eval;
  double dy[kStateSize];
  derivatives(N_VGetArrayPointer(solver_->y), dy, &eval);
  return eval.contact[static_cast<std::size_t>(side)];
}

}  // namespace plantar::sim
