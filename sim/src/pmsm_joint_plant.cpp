#include "plantar/sim/pmsm_joint_plant.hpp"

#include <arkode/arkode_erkstep.h>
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

// State vector layout: the physical state, then the energy ledgers (quadratures).
enum Index : sunindextype {
  kId,
  kIq,
  kThetaM,
  kOmegaM,
  kWinding,
  kLinkAngle,     // q of the link: follows theta_m / N exactly on a rigid shaft
  kLinkVelocity,
  kElectricalIn,
  kCopperLoss,
  kFrictionLoss,
  kExternalWork,
  kStateSize
};

constexpr double kSqrt3 = 1.7320508075688772;

struct DqVoltage {
  double d_V;
  double q_V;
};

// Averaged inverter: each leg's mean voltage is duty * V_bus; the star point floats, so the
// phase voltages are the legs' deviations from their mean. Dead time lowers a leg's effective
// duty when its current flows out of the leg (and raises it otherwise).
DqVoltage dq_voltage(const PhaseDuties& duties, double bus_V, double dead_time_fraction,
                     const std::array<double, 3>& phase_current_A, double theta_e_rad) {
  std::array<double, 3> d = {duties.a, duties.b, duties.c};
  for (int k = 0; k < 3; ++k) {
    if (phase_current_A[k] > 0) {
      d[k] -= dead_time_fraction;
    } else if (phase_current_A[k] < 0) {
      d[k] += dead_time_fraction;
    }
  }
  const double mean = (d[0] + d[1] + d[2]) / 3.0;
  const double va = (d[0] - mean) * bus_V;
  const double vb = (d[1] - mean) * bus_V;
  const double vc = (d[2] - mean) * bus_V;
  const double alpha = (2.0 * va - vb - vc) / 3.0;
  const double beta = (vb - vc) / kSqrt3;
  const double c = std::cos(theta_e_rad);
  const double s = std::sin(theta_e_rad);
  return {alpha * c + beta * s, -alpha * s + beta * c};
}

std::array<double, 3> phase_currents(double i_d, double i_q, double theta_e_rad) {
  const double c = std::cos(theta_e_rad);
  const double s = std::sin(theta_e_rad);
  const double alpha = i_d * c - i_q * s;
  const double beta = i_d * s + i_q * c;
  return {alpha, -0.5 * alpha + 0.5 * kSqrt3 * beta, -0.5 * alpha - 0.5 * kSqrt3 * beta};
}

}  // namespace

struct PmsmJointPlant::Solver {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix jacobian = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* cvode = nullptr;    // method cvode-bdf
  void* erk = nullptr;      // method arkode-erk
  double fixed_step_s = 0;  // the ERK fixed step last set
  DqVoltage last_dq{0, 0};

  ~Solver() {
    CVodeFree(&cvode);
    ERKStepFree(&erk);
    SUNLinSolFree(linear_solver);
    SUNMatDestroy(jacobian);
    N_VDestroy(abstol);
    N_VDestroy(y);
    SUNContext_Free(&context);
  }

  void create_cvode(PmsmJointPlant* plant, const SolverParams& tol) {
    cvode = CVodeCreate(CV_BDF, context);
    if (cvode == nullptr) {
      throw std::runtime_error("CVODE: CVodeCreate failed");
    }
    check(CVodeInit(cvode, &Solver::rhs, 0.0, y), "CVodeInit");
    check(CVodeSVtolerances(cvode, tol.relative_tolerance, abstol), "CVodeSVtolerances");
    check(CVodeSetUserData(cvode, plant), "CVodeSetUserData");
    jacobian = SUNDenseMatrix(kStateSize, kStateSize, context);
    linear_solver = SUNLinSol_Dense(y, jacobian, context);
    check(CVodeSetLinearSolver(cvode, linear_solver, jacobian), "CVodeSetLinearSolver");
    check(CVodeSetMaxNumSteps(cvode, 100000), "CVodeSetMaxNumSteps");
  }

  void create_erk(PmsmJointPlant* plant, const SolverParams& tol) {
    erk = ERKStepCreate(&Solver::rhs, 0.0, y, context);
    if (erk == nullptr) {
      throw std::runtime_error("ARKODE: ERKStepCreate failed");
    }
    check(ERKStepSVtolerances(erk, tol.relative_tolerance, abstol), "ERKStepSVtolerances");
    check(ERKStepSetUserData(erk, plant), "ERKStepSetUserData");
    check(ERKStepSetOrder(erk, 5), "ERKStepSetOrder");
    check(ERKStepSetMaxNumSteps(erk, 100000), "ERKStepSetMaxNumSteps");
  }

  // Integrates from t0 to t_end. `inputs_changed`: the right-hand side jumped (a multistep
  // method restarts its history); `state_changed`: y was modified from outside.
  void integrate(double t0, double t_end, bool inputs_changed, bool state_changed,
                 int erk_fixed_steps) {
    double t_reached = t0;
    if (cvode != nullptr) {
      if (inputs_changed || state_changed) {
        check(CVodeReInit(cvode, t0, y), "CVodeReInit");
      }
      check(CVodeSetStopTime(cvode, t_end), "CVodeSetStopTime");
      check(CVode(cvode, t_end, y, &t_reached, CV_NORMAL), "CVode");
    } else {
      // One-step method: an input jump at t0 needs no restart, but a state changed from outside
      // (locked rotor, opened bridge) must be handed to ARKODE, which keeps its own copy.
      if (state_changed) {
        check(ERKStepReset(erk, t0, y), "ERKStepReset");
      }
      if (erk_fixed_steps > 0) {
        const double h = (t_end - t0) / erk_fixed_steps;
        if (h != fixed_step_s) {
          check(ERKStepSetFixedStep(erk, h), "ERKStepSetFixedStep");
          fixed_step_s = h;
        }
      }
      check(ERKStepSetStopTime(erk, t_end), "ERKStepSetStopTime");
      check(ERKStepEvolve(erk, t_end, y, &t_reached, ARK_NORMAL), "ERKStepEvolve");
    }
  }

  static int rhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user) {
    const auto& plant = *static_cast<const PmsmJointPlant*>(user);
    const double* s = N_VGetArrayPointer(y);
    double* ds = N_VGetArrayPointer(ydot);
    plant.derivatives(s, ds);
    return 0;
  }
};

PmsmJointPlant::PmsmJointPlant(const PmsmJointParams& params, const PmsmJointState& initial)
    : params_(params), solver_(std::make_unique<Solver>()), bus_V_(params.inverter.bus_voltage_V) {
  Solver& sv = *solver_;
  create_state_vectors(kStateSize, sv.context, sv.y, sv.abstol);
  double* y = N_VGetArrayPointer(sv.y);
  y[kId] = initial.i_d_A;
  y[kIq] = initial.i_q_A;
  y[kThetaM] = initial.theta_motor_rad;
  y[kOmegaM] = initial.omega_motor_rad_s;
  y[kWinding] = initial.winding_C;
  y[kLinkAngle] = initial.theta_motor_rad / params.gear_ratio;
  y[kLinkVelocity] = initial.omega_motor_rad_s / params.gear_ratio;
  validate_imperfections(params.imperfections, "PmsmJointParams.imperfections");

  const SolverParams& tol = params.solver;
  double* atol = N_VGetArrayPointer(sv.abstol);
  atol[kId] = atol[kIq] = tol.absolute_tolerance_current_A;
  atol[kThetaM] = tol.absolute_tolerance_angle_rad;
  atol[kOmegaM] = tol.absolute_tolerance_speed_rad_s;
  atol[kWinding] = 1e-6;
  atol[kLinkAngle] = tol.absolute_tolerance_angle_rad;
  atol[kLinkVelocity] = tol.absolute_tolerance_speed_rad_s;
  for (sunindextype k = kElectricalIn; k < kStateSize; ++k) {
    atol[k] = 1e-9;  // J
  }

  if (tol.method == IntegrationMethod::kCvodeBdf) {
    sv.create_cvode(this, tol);
  } else {
    sv.create_erk(this, tol);
  }
}

PmsmJointPlant::~PmsmJointPlant() = default;

void PmsmJointPlant::set_duties(const PhaseDuties& duties) {
  const PhaseDuties clamped{std::clamp(duties.a, 0.0, 1.0), std::clamp(duties.b, 0.0, 1.0),
                            std::clamp(duties.c, 0.0, 1.0)};
  inputs_changed_ =
      inputs_changed_ || clamped.a != duties_.a || clamped.b != duties_.b || clamped.c != duties_.c;
  duties_ = clamped;
}

void PmsmJointPlant::set_bus_voltage(double bus_V) {
  inputs_changed_ = inputs_changed_ || bus_V != bus_V_;
  bus_V_ = bus_V;
}

void PmsmJointPlant::set_external_torque(double torque_Nm) {
  inputs_changed_ = inputs_changed_ || torque_Nm != external_torque_Nm_;
  external_torque_Nm_ = torque_Nm;
}

void PmsmJointPlant::set_rotor_locked(bool locked) {
  inputs_changed_ = inputs_changed_ || locked != rotor_locked_;
  rotor_locked_ = locked;
  if (locked) {
    N_VGetArrayPointer(solver_->y)[kOmegaM] = 0.0;  // a blocked rotor stops at once
    state_changed_ = true;
  }
}

void PmsmJointPlant::set_bridge_enabled(bool enabled) {
  inputs_changed_ = inputs_changed_ || enabled != bridge_enabled_;
  bridge_enabled_ = enabled;
  double* y = N_VGetArrayPointer(solver_->y);
  if (!enabled && (y[kId] != 0.0 || y[kIq] != 0.0)) {
    y[kId] = 0.0;
    y[kIq] = 0.0;
    state_changed_ = true;
  }
}

void PmsmJointPlant::prescribe_motion(double theta_motor_rad, double omega_motor_rad_s,
                                      double alpha_motor_rad_s2) {
  if (!std::isfinite(theta_motor_rad) || !std::isfinite(omega_motor_rad_s) ||
      !std::isfinite(alpha_motor_rad_s2)) {
    throw std::invalid_argument("PmsmJointPlant::prescribe_motion: non-finite motion");
  }
  double* y = N_VGetArrayPointer(solver_->y);
  y[kThetaM] = theta_motor_rad;
  y[kOmegaM] = omega_motor_rad_s;
  motion_prescribed_ = true;
  prescribed_alpha_rad_s2_ = alpha_motor_rad_s2;
  state_changed_ = true;
  inputs_changed_ = true;
}

void PmsmJointPlant::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("PmsmJointPlant::advance: dt_s must be positive and finite");
  }
  Solver& sv = *solver_;
  const double t_end = time_s_ + dt_s;
  // The right-hand side jumps with the inputs: a multistep method restarts its history here.
  sv.integrate(time_s_, t_end, inputs_changed_, state_changed_,
               params_.solver.erk_fixed_steps_per_advance);
  inputs_changed_ = false;
  state_changed_ = false;
  time_s_ = t_end;
  const double* y = N_VGetArrayPointer(sv.y);
  energy_ = {y[kElectricalIn], y[kCopperLoss], y[kFrictionLoss], y[kExternalWork]};
}

void PmsmJointPlant::derivatives(const double* s, double* ds) const {
  const MotorParams& m = params_.motor;
  const LoadParams& load = params_.load;
  const JointImperfections& imp = params_.imperfections;
  const double N = params_.gear_ratio;
  const double theta_e = m.pole_pairs * s[kThetaM];
  const double omega_e = m.pole_pairs * s[kOmegaM];
  const double dead_fraction = params_.inverter.dead_time_s * params_.inverter.pwm_frequency_Hz;
  const DqVoltage v =
      dq_voltage(duties_, bus_V_, dead_fraction, phase_currents(s[kId], s[kIq], theta_e), theta_e);
  solver_->last_dq = v;

  const double i_d = s[kId];
  const double i_q = s[kIq];
  const double R = resistance_ohm(s[kWinding]);
  // The sixth flux harmonic scales the q-axis back-EMF as it scales the torque (power balance).
  const double flux_q = m.flux_linkage_Wb * ripple_factor(s[kThetaM]);
  ds[kId] = (v.d_V - R * i_d + omega_e * m.inductance_q_H * i_q) / m.inductance_d_H;
  ds[kIq] = (v.q_V - R * i_q - omega_e * (m.inductance_d_H * i_d + flux_q)) / m.inductance_q_H;
  if (!bridge_enabled_) {
    ds[kId] = 0.0;  // open windings carry no current (set_bridge_enabled zeroed them)
    ds[kIq] = 0.0;
  }

  // Output-side torques on the motor side of the shaft (gear output) and on the link.
  const double drive_Nm = N * (electromagnetic_torque(i_d, i_q, s[kThetaM]) + cogging_Nm(s[kThetaM]));
  const double q = imp.compliant() ? s[kLinkAngle] : s[kThetaM] / N;
  const double q_dot = imp.compliant() ? s[kLinkVelocity] : s[kOmegaM] / N;
  const double friction = load.viscous_Nms_per_rad * q_dot +
                          load.coulomb_Nm * std::tanh(q_dot / load.coulomb_smoothing_rad_s);
  const double gravity = load.gravity_torque_Nm * std::sin(q);
  const double link_Nm = external_torque_Nm_ - friction - gravity;
  double gear_ddot = 0;  // d2(theta_m / N)/dt2
  double q_ddot = 0;
  if (imp.compliant()) {
    const double shaft = shaft_torque_Nm(s[kThetaM] / N - q, s[kOmegaM] / N - q_dot);
    gear_ddot = (drive_Nm - shaft) / (m.rotor_inertia_kgm2 * N * N);
    q_ddot = (shaft + link_Nm) / load.inertia_kgm2;
  } else {
    gear_ddot = q_ddot = (drive_Nm + link_Nm) / params_.output_inertia_kgm2();
  }
  ds[kThetaM] = rotor_locked_ ? 0.0 : s[kOmegaM];
  ds[kOmegaM] = rotor_locked_ ? 0.0 : N * gear_ddot;
  if (!imp.compliant() || rotor_locked_) {
    // Rigid: the link is the gear output (a locked rotor holds a compliant link too: the
    // blocked-rotor runs need no shaft dynamics).
    ds[kLinkAngle] = ds[kThetaM] / N;
    ds[kLinkVelocity] = ds[kOmegaM] / N;
  } else {
    ds[kLinkAngle] = q_dot;
    ds[kLinkVelocity] = q_ddot;
  }

  const double copper_W = 1.5 * R * (i_d * i_d + i_q * i_q);
  const ThermalParams& th = params_.thermal;
  ds[kWinding] = (copper_W - (s[kWinding] - th.ambient_C) / th.thermal_resistance_K_per_W) /
                 th.heat_capacity_J_per_K();
  ds[kElectricalIn] = bridge_enabled_ ? 1.5 * (v.d_V * i_d + v.q_V * i_q) : 0.0;
  ds[kCopperLoss] = copper_W;
  const double q_dot_moving = rotor_locked_ ? 0.0 : q_dot;
  ds[kFrictionLoss] = friction * q_dot_moving;
  ds[kExternalWork] = external_torque_Nm_ * q_dot_moving;
  if (motion_prescribed_) {  // the multibody owns the mechanics (prescribe_motion)
    ds[kOmegaM] = prescribed_alpha_rad_s2_;
    ds[kFrictionLoss] = 0.0;
    ds[kExternalWork] = 0.0;
  }
}

double PmsmJointPlant::resistance_ohm(double winding_C) const {
  const JointImperfections& imp = params_.imperfections;
  return params_.motor.phase_resistance_ohm *
         (1.0 + imp.resistance_tempco_per_K * (winding_C - imp.resistance_reference_C));
}

double PmsmJointPlant::ripple_factor(double theta_motor_rad) const {
  return 1.0 + params_.imperfections.torque_ripple_fraction *
                   std::sin(6.0 * params_.motor.pole_pairs * theta_motor_rad);
}

double PmsmJointPlant::cogging_Nm(double theta_motor_rad) const {
  const JointImperfections& imp = params_.imperfections;
  return imp.cogging_torque_Nm * std::sin(imp.cogging_periods_per_rev * theta_motor_rad);
}

// Spring through the backlash dead band, damper only while engaged. deflection = gear output
// minus link angle.
double PmsmJointPlant::shaft_torque_Nm(double deflection_rad, double rate_rad_s) const {
  const JointImperfections& imp = params_.imperfections;
  const double half_gap = 0.5 * imp.backlash_rad;
  if (std::abs(deflection_rad) <= half_gap) {
    return 0.0;
  }
  const double wound = deflection_rad - std::copysign(half_gap, deflection_rad);
  return imp.shaft_stiffness_Nm_per_rad * wound + imp.shaft_damping_Nms_per_rad * rate_rad_s;
}

double PmsmJointPlant::electromagnetic_torque(double i_d_A, double i_q_A,
                                              double theta_motor_rad) const {
  const MotorParams& m = params_.motor;
  return 1.5 * m.pole_pairs *
         (m.flux_linkage_Wb * ripple_factor(theta_motor_rad) * i_q_A +
          (m.inductance_d_H - m.inductance_q_H) * i_d_A * i_q_A);
}

PmsmJointState PmsmJointPlant::state() const {
  const double* y = N_VGetArrayPointer(solver_->y);
  return {y[kId], y[kIq], y[kThetaM], y[kOmegaM], y[kWinding]};
}

double PmsmJointPlant::output_angle_rad() const {
  if (params_.imperfections.compliant()) {
    return N_VGetArrayPointer(solver_->y)[kLinkAngle];
  }
  return state().theta_motor_rad / params_.gear_ratio;
}

double PmsmJointPlant::output_velocity_rad_s() const {
  if (params_.imperfections.compliant()) {
    return N_VGetArrayPointer(solver_->y)[kLinkVelocity];
  }
  return state().omega_motor_rad_s / params_.gear_ratio;
}

double PmsmJointPlant::electrical_angle_rad() const {
  return params_.motor.pole_pairs * state().theta_motor_rad;
}

double PmsmJointPlant::electromagnetic_torque_Nm() const {
  const PmsmJointState s = state();
  return electromagnetic_torque(s.i_d_A, s.i_q_A, s.theta_motor_rad);
}

std::array<double, 3> PmsmJointPlant::phase_currents_A() const {
  const PmsmJointState s = state();
  return phase_currents(s.i_d_A, s.i_q_A, electrical_angle_rad());
}

std::array<double, 2> PmsmJointPlant::dq_voltage_V() const {
  return {solver_->last_dq.d_V, solver_->last_dq.q_V};
}

double PmsmJointPlant::magnetic_energy_J() const {
  const PmsmJointState s = state();
  const MotorParams& m = params_.motor;
  return 0.75 * (m.inductance_d_H * s.i_d_A * s.i_d_A + m.inductance_q_H * s.i_q_A * s.i_q_A);
}

double PmsmJointPlant::kinetic_energy_J() const {
  const double q_dot = output_velocity_rad_s();
  return 0.5 * params_.output_inertia_kgm2() * q_dot * q_dot;
}

double PmsmJointPlant::potential_energy_J() const {
  return params_.load.gravity_torque_Nm * (1.0 - std::cos(output_angle_rad()));
}

}  // namespace plantar::sim
