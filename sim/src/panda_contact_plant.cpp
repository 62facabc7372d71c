#include "plantar/sim/panda_contact_plant.hpp"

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

#include <Eigen/Cholesky>

namespace plantar::sim {
namespace {

// State: q (7), q_dot (7), the two work ledgers, the object face's u and u_dot (held at 0 for a
// massless object).
constexpr sunindextype kQ = 0;
constexpr sunindextype kQd = 7;
constexpr sunindextype kActuatorWork = 14;
constexpr sunindextype kMaterialWork = 15;
constexpr sunindextype kFace = 16;
constexpr sunindextype kFaceRate = 17;
constexpr sunindextype kStateSize = 18;

void check_range(double value, double lo, double hi, const char* field) {
  if (!(value >= lo && value <= hi)) {
    throw std::invalid_argument("PandaContactPlant: SoftObjectParams.mismatch." +
                                std::string(field) + " = " + std::to_string(value) +
                                " must be in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  }
}

void validate(const ContactMismatch& m) {
  check_range(m.exponent, 1, 3, "exponent");
  check_range(m.reference_penetration_m, 1e-3, 0.5, "reference_penetration_m");
  check_range(m.stiffening_length_m, 1e-3, 1, "stiffening_length_m");
  if (m.object_mass_kg != 0) {
    check_range(m.object_mass_kg, 1e-3, 10, "object_mass_kg");
  }
  check_range(m.skin_stiffness_N_per_m, 1e3, 1e7, "skin_stiffness_N_per_m");
  check_range(m.skin_damping_ratio, 0, 2, "skin_damping_ratio");
  check_range(m.force_sensor_delay_s, 0, 0.05, "force_sensor_delay_s");
}
constexpr int kRoots = 2;  // z, alpha z + beta z_dot

}  // namespace

// CVODE with a dense direct solver and root finding; owns every SUNDIALS object.
struct PandaContactPlant::Solver {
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
    static_cast<const PandaContactPlant*>(user)->derivatives(N_VGetArrayPointer(y),
                                                             N_VGetArrayPointer(ydot));
    return 0;
  }
  static int root(sunrealtype /*t*/, N_Vector y, sunrealtype* g, void* user) {
    static_cast<const PandaContactPlant*>(user)->roots(N_VGetArrayPointer(y), g);
    return 0;
  }
};

PandaContactPlant::PandaContactPlant(const PandaParams& params, const SoftObjectParams& object,
                                     const PandaVector& q0, const PandaVector& qd0,
                                     const PlantTolerances& tol)
    : params_(params), model_(params.dynamics()), object_(object) {
  if (!q0.allFinite() || !qd0.allFinite() || !(object.stiffness_N_per_m >= 0) ||
      !(object.damping_Ns_per_m >= 0) || !object.surface_point_m.allFinite() ||
      !(object.normal.norm() > 0)) {
    throw std::invalid_argument("PandaContactPlant: non-finite state or bad object parameters");
  }
  validate(object.mismatch);
  object_.normal.normalize();
  solver_ = std::make_unique<Solver>();
  Solver& sv = *solver_;
  create_state_vectors(kStateSize, sv.context, sv.y, sv.abstol);
  double* y = N_VGetArrayPointer(sv.y);
  double* atol = N_VGetArrayPointer(sv.abstol);
  for (int i = 0; i < 7; ++i) {
    y[kQ + i] = q0(i);
    y[kQd + i] = qd0(i);
    atol[kQ + i] = tol.absolute_angle_rad;
    atol[kQd + i] = tol.absolute_speed_rad_s;
  }
  atol[kActuatorWork] = atol[kMaterialWork] = 1e-9;
  y[kFace] = y[kFaceRate] = 0.0;
  atol[kFace] = 1e-10;
  atol[kFaceRate] = 1e-8;
  sv.cvode = CVodeCreate(CV_BDF, sv.context);
  if (sv.cvode == nullptr) {
    throw std::runtime_error("CVODE: CVodeCreate failed");
  }
  check(CVodeInit(sv.cvode, &Solver::rhs, 0.0, sv.y), "CVodeInit");
  check(CVodeSVtolerances(sv.cvode, tol.relative, sv.abstol), "CVodeSVtolerances");
  check(CVodeSetUserData(sv.cvode, this), "CVodeSetUserData");
  sv.jacobian = SUNDenseMatrix(kStateSize, kStateSize, sv.context);
  sv.linear_solver = SUNLinSol_Dense(sv.y, sv.jacobian, sv.context);
  check(CVodeSetLinearSolver(sv.cvode, sv.linear_solver, sv.jacobian), "CVodeSetLinearSolver");
  check(CVodeSetMaxNumSteps(sv.cvode, 100000), "CVodeSetMaxNumSteps");
  check(CVodeRootInit(sv.cvode, kRoots, &Solver::root), "CVodeRootInit");
  force_history_.emplace_back(0.0, contact_force_N());
}

PandaContactPlant::~PandaContactPlant() = default;

double PandaContactPlant::material_force_N(double z_m, double z_dot_mps) const {
  const double alpha = object_.stiffness_N_per_m, beta = object_.damping_Ns_per_m;
  const ContactMismatch& m = object_.mismatch;
  switch (m.law) {
    case ContactLaw::kHuntCrossley: {
      const double zr = m.reference_penetration_m;
      return std::pow(z_m / zr, m.exponent) * (alpha * zr + beta * z_dot_mps);
    }
    case ContactLaw::kStiffening: {
      const double r = z_m / m.stiffening_length_m;
      return alpha * z_m * (1.0 + r * r) + beta * z_dot_mps;
    }
    case ContactLaw::kKelvinVoigt:
      break;
  }
  return alpha * z_m + beta * z_dot_mps;
}

PandaContactPlant::Contact PandaContactPlant::contact_at(const PandaVector& q,
                                                         const PandaVector& qd, double u_m,
                                                         double u_dot_mps) const {
  Contact c;
  Pose3<double> pose;
  PandaDynamics::Jacobian jac;
  model_.chain().forward_and_jacobian(q, pose, jac);
  const Eigen::Vector3d& n = object_.normal;
  c.j1 = n.transpose() * jac.topRows<3>();
  c.z_m = n.dot(pose.translation() - object_.surface_point_m);
  c.z_dot_mps = c.j1.dot(qd);
  if (!massive()) {
    if (c.z_m > 0.0) {
      c.unclipped_N = material_force_N(c.z_m, c.z_dot_mps);
      c.force_N = std::max(0.0, c.unclipped_N);
    }
    return c;
  }
  const ContactMismatch& m = object_.mismatch;
  const double gap_m = c.z_m - u_m;  // > 0: the tool presses the face
  if (gap_m > 0.0) {
    const double d_skin = 2.0 * m.skin_damping_ratio *
                          std::sqrt(m.skin_stiffness_N_per_m * m.object_mass_kg);
    c.unclipped_N = m.skin_stiffness_N_per_m * gap_m + d_skin * (c.z_dot_mps - u_dot_mps);
    c.force_N = std::max(0.0, c.unclipped_N);
  }
  c.face_force_N = u_m > 0.0 ? material_force_N(u_m, u_dot_mps)
                             : object_.stiffness_N_per_m * u_m + object_.damping_Ns_per_m * u_dot_mps;
  return c;
}

PandaContactPlant::Contact PandaContactPlant::contact_at_state(const double* y) const {
  return contact_at(Eigen::Map<const PandaVector>(y + kQ), Eigen::Map<const PandaVector>(y + kQd),
                    y[kFace], y[kFaceRate]);
}

void PandaContactPlant::derivatives(const double* y, double* dy) const {
  const Eigen::Map<const PandaVector> q(y + kQ);
  const Eigen::Map<const PandaVector> qd(y + kQd);
  const Contact c = contact_at_state(y);
  // tau + J^T F = M q_ddot + h with F = -f n: J^T F = -f J_1^T.
  const PandaVector rhs = tau_ - c.force_N * c.j1.transpose() - model_.bias_forces(q, qd);
  const PandaVector qdd = model_.mass_matrix(q).llt().solve(rhs);
  for (int i = 0; i < 7; ++i) {
    dy[kQ + i] = qd(i);
    dy[kQd + i] = qdd(i);
  }
  dy[kActuatorWork] = tau_.dot(qd);
  dy[kMaterialWork] = c.force_N * c.z_dot_mps;
  dy[kFace] = massive() ? y[kFaceRate] : 0.0;
  dy[kFaceRate] = massive() ? (c.force_N - c.face_force_N) / object_.mismatch.object_mass_kg : 0.0;
}

void PandaContactPlant::roots(const double* y, double* g) const {
  const Contact c = contact_at_state(y);
  const double gap_m = c.z_m - (massive() ? y[kFace] : 0.0);
  g[0] = gap_m;
  // Only meaningful in contact; outside it stays positive so that it raises no events.
  g[1] = gap_m > 0.0 ? c.unclipped_N : 1.0;
}

void PandaContactPlant::set_torques(const PandaVector& tau_Nm) {
  if (!tau_Nm.allFinite()) {
    throw std::invalid_argument("PandaContactPlant::set_torques: non-finite torque");
  }
  inputs_changed_ = inputs_changed_ || tau_Nm != tau_;
  tau_ = tau_Nm;
}

void PandaContactPlant::record_events(const int* flags) {
  if (flags[0] > 0) {
    events_.push_back({time_s_, ContactEventKind::kTouch});
  } else if (flags[0] < 0) {
    events_.push_back({time_s_, ContactEventKind::kRelease});
  }
  if (flags[1] < 0) {
    events_.push_back({time_s_, ContactEventKind::kForceZero});
  }
}

void PandaContactPlant::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("PandaContactPlant::advance: dt_s must be positive and finite");
  }
  Solver& sv = *solver_;
  const double t_end = time_s_ + dt_s;
  bool restart = inputs_changed_;
  inputs_changed_ = false;
  while (time_s_ < t_end) {
    if (restart) {
      check(CVodeReInit(sv.cvode, time_s_, sv.y), "CVodeReInit");
    }
    check(CVodeSetStopTime(sv.cvode, t_end), "CVodeSetStopTime");
    double t_reached = time_s_;
    const int flag = CVode(sv.cvode, t_end, sv.y, &t_reached, CV_NORMAL);
    check(flag, "CVode");
    time_s_ = t_reached;
    if (flag == CV_ROOT_RETURN) {
      int flags[kRoots] = {0, 0};
      check(CVodeGetRootInfo(sv.cvode, flags), "CVodeGetRootInfo");
      record_events(flags);
      restart = true;  // the right-hand side changes its form here
    } else {
      time_s_ = t_end;
    }
  }
  // The sensor's delay line: keep the newest sample at or before time - delay, and all after it.
  force_history_.emplace_back(time_s_, contact_force_N());
  const double t_seen = time_s_ - object_.mismatch.force_sensor_delay_s;
  while (force_history_.size() > 1 && force_history_[1].first <= t_seen + 1e-12) {
    force_history_.pop_front();
  }
}

PandaVector PandaContactPlant::q() const {
  return Eigen::Map<const PandaVector>(N_VGetArrayPointer(solver_->y) + kQ);
}

PandaVector PandaContactPlant::qd() const {
  return Eigen::Map<const PandaVector>(N_VGetArrayPointer(solver_->y) + kQd);
}

PandaVector PandaContactPlant::qdd() const {
  double dy[kStateSize];
  derivatives(N_VGetArrayPointer(solver_->y), dy);
  return Eigen::Map<const PandaVector>(dy + kQd);
}

double PandaContactPlant::penetration_m() const {
  return contact_at_state(N_VGetArrayPointer(solver_->y)).z_m;
}
double PandaContactPlant::penetration_rate_mps() const {
  return contact_at_state(N_VGetArrayPointer(solver_->y)).z_dot_mps;
}
double PandaContactPlant::contact_force_N() const {
  return contact_at_state(N_VGetArrayPointer(solver_->y)).force_N;
}
double PandaContactPlant::object_face_displacement_m() const {
  return N_VGetArrayPointer(solver_->y)[kFace];
}

double PandaContactPlant::sensed_force_N() const {
  const double t_seen = time_s_ - object_.mismatch.force_sensor_delay_s;
  return force_history_.front().first <= t_seen + 1e-12 ? force_history_.front().second : 0.0;
}

ArmEnergy PandaContactPlant::energy() const {
  const double* y = N_VGetArrayPointer(solver_->y);
  ArmEnergy e;
  e.kinetic_J = model_.kinetic_energy(q(), qd());
  e.potential_J = model_.potential_energy(q());
  e.actuator_work_J = y[kActuatorWork];
  e.material_work_J = y[kMaterialWork];
  return e;
}

}  // namespace plantar::sim
