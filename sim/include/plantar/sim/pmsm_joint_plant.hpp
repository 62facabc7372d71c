// SUNDIALS (CVODE) model of one joint: PMSM dq electrical dynamics with back-EMF and cross-
// coupling, an averaged three-phase inverter driven by duties and the bus voltage (optional dead
// time), a rigid gear, output friction (viscous + smooth Coulomb), a gravity-loaded link and the
// winding's first-order thermal model. Optional effects the controllers' nominal model lacks
// (JointImperfections, all off by default): a compliant shaft with backlash between gear and
// link, cogging, sixth-harmonic torque ripple, winding resistance rising with temperature.
// The energy balance below holds with them off (the tests check it there); with a compliant
// shaft the spring's energy is not in potential_energy_J().
//
// Conventions: amplitude-invariant Clarke/Park, theta_e = p * theta_m (the plant's true
// electrical angle; encoder offsets are the firmware's business), output angle q = theta_m / N.
// Energy ledgers are integrated with the state so that the balance
//   E_in + E_ext = E_copper + dW_magnetic + dE_kinetic + dE_potential + E_friction
// can be checked (tests/sim). Inputs are held constant over each advance() (zero-order hold, as
// a PWM period does); CVODE is re-initialised when they change, since the right-hand side jumps.
#pragma once

#include <array>
#include <memory>

#include "plantar/sim/pmsm_joint_params.hpp"

namespace plantar::sim {

struct PmsmJointState {
  double i_d_A = 0;
  double i_q_A = 0;
  double theta_motor_rad = 0;
  double omega_motor_rad_s = 0;
  double winding_C = 25;
};

struct EnergyLedger {
  double electrical_in_J = 0;  // ∫ 1.5 (v_d i_d + v_q i_q) dt, into the windings
  double copper_loss_J = 0;    // ∫ 1.5 R (i_d² + i_q²) dt
  double friction_loss_J = 0;  // ∫ (viscous + Coulomb torque) q̇ dt, output side
  double external_work_J = 0;  // ∫ tau_ext q̇ dt, done on the link from outside
};

struct PhaseDuties {
  double a = 0.5;  // high-side on-time fraction of each leg, 0..1
  double b = 0.5;
  double c = 0.5;
};

class PmsmJointPlant {
 public:
  PmsmJointPlant(const PmsmJointParams& params, const PmsmJointState& initial);
  ~PmsmJointPlant();
  PmsmJointPlant(const PmsmJointPlant&) = delete;
  PmsmJointPlant& operator=(const PmsmJointPlant&) = delete;

  // Inputs, held over the next advance(). Duties are clamped to [0, 1].
  void set_duties(const PhaseDuties& duties);
  void set_bus_voltage(double bus_V);
  void set_external_torque(double torque_Nm);  // on the output shaft
  void set_rotor_locked(bool locked);          // blocked-rotor experiments
  // All six switches open (coast): the winding currents fall to zero at once. Valid while the
  // line-to-line back-EMF stays below the bus (no diode regeneration), i.e. for output speeds
  // below V_bus / (sqrt(3) psi_f p N), ~1.8 rad/s for the reference joint.
  void set_bridge_enabled(bool enabled);
  // Mechanical side imposed from outside (a multibody co-simulation, sim/twin): the rotor
  // restarts at (theta, omega) and, until the next call, turns with the constant acceleration
  // alpha (motor side); the gear, link, friction and gravity are then the multibody's, and
  // this plant integrates the windings and their temperature only (friction and external-work
  // ledgers stay zero). Once called, the plant's own mechanical model is off for good.
  void prescribe_motion(double theta_motor_rad, double omega_motor_rad_s,
                        double alpha_motor_rad_s2);

  // Integrates to time_s() + dt_s. Throws std::runtime_error if CVODE fails.
  void advance(double dt_s);

  double time_s() const { return time_s_; }
  PmsmJointState state() const;
  const EnergyLedger& energy() const { return energy_; }

  double output_angle_rad() const;  // the link's (after the shaft when it is compliant)
  double output_velocity_rad_s() const;
  double electrical_angle_rad() const;       // p * theta_m, unwrapped
  double electromagnetic_torque_Nm() const;  // motor side
  std::array<double, 3> phase_currents_A() const;
  std::array<double, 2> dq_voltage_V() const;  // v_d, v_q applied over the last interval

  // Stored energies at the present state (for the balance check).
  double magnetic_energy_J() const;
  double kinetic_energy_J() const;
  double potential_energy_J() const;

  const PmsmJointParams& params() const { return params_; }

 private:
  struct Solver;
  friend struct Solver;

  // Right-hand side of the state equations (layout in pmsm_joint_plant.cpp).
  void derivatives(const double* state, double* state_dot) const;
  double electromagnetic_torque(double i_d_A, double i_q_A, double theta_motor_rad) const;
  double resistance_ohm(double winding_C) const;
  double ripple_factor(double theta_motor_rad) const;
  double cogging_Nm(double theta_motor_rad) const;  // motor side
  double shaft_torque_Nm(double deflection_rad, double rate_rad_s) const;

  PmsmJointParams params_;
  std::unique_ptr<Solver> solver_;
  PhaseDuties duties_;
  double bus_V_;
  double external_torque_Nm_ = 0;
  bool rotor_locked_ = false;
  bool bridge_enabled_ = true;
  bool inputs_changed_ = true;
  bool state_changed_ = false;  // y modified outside the integrator (lock, open bridge)

  bool motion_prescribed_ = false;  // prescribe_motion() was called
  double prescribed_alpha_rad_s2_ = 0;
  double time_s_ = 0;
  EnergyLedger energy_;
};

}  // namespace plantar::sim
