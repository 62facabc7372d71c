// PmsmJointPlant::prescribe_motion (the twin's hook): the rotor follows the prescribed motion
// exactly, and the windings shorted through a centred bridge (zero dq voltage) settle on the
// closed-form short-circuit currents of a rotor turning at that speed:
//   0 = -R i_d + w_e L i_q,  0 = -R i_q - w_e (L i_d + psi)
//   => i_q = -w_e psi R / (R^2 + w_e^2 L^2),  i_d = w_e L i_q / R   (L_d = L_q = L).
#include <gtest/gtest.h>

#include "plantar/sim/pmsm_joint_plant.hpp"

namespace ps = plantar::sim;

TEST(PmsmPrescribedMotion, RotorFollowsAndShortCircuitCurrentsMatchClosedForm) {
  ps::PmsmJointParams p = ps::load_pmsm_joint_params(ps::default_joint_config_path());
  p.solver.method = ps::IntegrationMethod::kCvodeBdf;
  ps::PmsmJointPlant plant(p, {});
  const double omega_m = 20.0;  // rad/s motor side (0.56 rad/s output)
  plant.prescribe_motion(1.0, omega_m, 0.0);
  plant.set_duties({0.5, 0.5, 0.5});
  const double dt = 1.0 / p.inverter.pwm_frequency_Hz;
  for (int k = 0; k < 400; ++k) {  // 20 ms = 19 electrical time constants L/R
    plant.advance(dt);
  }
  const ps::PmsmJointState s = plant.state();
  EXPECT_NEAR(s.theta_motor_rad, 1.0 + omega_m * 400 * dt, 1e-7);
  EXPECT_NEAR(s.omega_motor_rad_s, omega_m, 1e-9);
  const double R = p.motor.phase_resistance_ohm, L = p.motor.inductance_q_H;
  const double w_e = p.motor.pole_pairs * omega_m;
  const double iq = -w_e * p.motor.flux_linkage_Wb * R / (R * R + w_e * w_e * L * L);
  const double id = w_e * L * iq / R;
  EXPECT_NEAR(s.i_q_A, iq, 1e-3 * std::abs(iq));
  EXPECT_NEAR(s.i_d_A, id, 1e-3 * std::abs(id));
  EXPECT_EQ(plant.energy().friction_loss_J, 0.0);  // the multibody owns the mechanics
}

TEST(PmsmPrescribedMotion, ConstantAccelerationIsIntegrated) {
  const ps::PmsmJointParams p = ps::load_pmsm_joint_params(ps::default_joint_config_path());
  ps::PmsmJointPlant plant(p, {});
  plant.prescribe_motion(0.0, 2.0, 100.0);
  plant.advance(0.01);
  EXPECT_NEAR(plant.state().theta_motor_rad, 2.0 * 0.01 + 0.5 * 100.0 * 1e-4, 1e-8);
  EXPECT_NEAR(plant.state().omega_motor_rad_s, 2.0 + 100.0 * 0.01, 1e-8);
}
