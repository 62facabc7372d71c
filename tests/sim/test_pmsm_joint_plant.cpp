// The PMSM joint plant against closed forms (RL step, short-circuit steady state) and the
// energy balance; the config loader against good and bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "plantar/sim/pmsm_joint_plant.hpp"

namespace {

using plantar::sim::IntegrationMethod;
using plantar::sim::PhaseDuties;
using plantar::sim::PmsmJointParams;
using plantar::sim::PmsmJointPlant;
using plantar::sim::PmsmJointState;

PmsmJointParams default_params() {
  return plantar::sim::load_pmsm_joint_params(plantar::sim::default_joint_config_path());
}

// Every plant check runs with both integrators.
struct Integrator {
  IntegrationMethod method;
  int erk_fixed_steps;  // 0 = adaptive
  const char* name;
};

class PlantTest : public ::testing::TestWithParam<Integrator> {
 protected:
  static PmsmJointParams params() {
    PmsmJointParams p = default_params();
    p.solver.method = GetParam().method;
    p.solver.erk_fixed_steps_per_advance = GetParam().erk_fixed_steps;
    return p;
  }
};

// Duties for a stationary-frame voltage by plain sinusoidal modulation: leg x at 0.5 + v_x/V_bus.
// Written here independently of common/'s SVPWM.
PhaseDuties duties_for_alpha_beta(double alpha_V, double beta_V, double bus_V) {
  const double va = alpha_V;
  const double vb = -0.5 * alpha_V + 0.5 * std::sqrt(3.0) * beta_V;
  const double vc = -0.5 * alpha_V - 0.5 * std::sqrt(3.0) * beta_V;
  return {0.5 + va / bus_V, 0.5 + vb / bus_V, 0.5 + vc / bus_V};
}

PhaseDuties duties_for_dq(double d_V, double q_V, double theta_e_rad, double bus_V) {
  const double c = std::cos(theta_e_rad);
  const double s = std::sin(theta_e_rad);
  return duties_for_alpha_beta(d_V * c - q_V * s, d_V * s + q_V * c, bus_V);
}

TEST(PmsmJointParams, DefaultFileHoldsTheReferenceJoint) {
  const PmsmJointParams p = default_params();
  EXPECT_EQ(p.motor.pole_pairs, 14);
  EXPECT_NEAR(p.motor.torque_constant_Nm_per_A(), 0.63, 1e-12);  // 1.5 * 14 * 0.03
  EXPECT_NEAR(p.output_inertia_kgm2(), 1.5e-4 * 36 * 36 + 0.6, 1e-12);
  EXPECT_NEAR(p.thermal.heat_capacity_J_per_K(), 30.0, 1e-12);  // 60 s / 2 K/W
}

TEST(PmsmJointParams, MissingOrBadKeyNamesFileAndKey) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string source = plantar::sim::default_joint_config_path();
  std::ifstream in(source);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  const std::string missing_path = (dir / "plantar_missing_key.toml").string();
  std::string missing = text;
  missing.replace(missing.find("pole_pairs = 14"), 15, "");
  std::ofstream(missing_path) << missing;
  try {
    plantar::sim::load_pmsm_joint_params(missing_path);
    FAIL() << "a missing key must be rejected";
  } catch (const plantar::sim::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("motor.pole_pairs' is missing"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(missing_path), std::string::npos) << e.what();
  }

  const std::string negative_path = (dir / "plantar_negative_key.toml").string();
  std::string negative = text;
  negative.replace(negative.find("phase_resistance_ohm = 0.12"), 27, "phase_resistance_ohm = -1");
  std::ofstream(negative_path) << negative;
  EXPECT_THROW(plantar::sim::load_pmsm_joint_params(negative_path), plantar::sim::ConfigError);

  const std::string method_path = (dir / "plantar_bad_method.toml").string();
  std::string bad_method = text;
  bad_method.replace(bad_method.find("method = \"arkode-erk\""), 20, "method = \"euler\"");
  std::ofstream(method_path) << bad_method;
  EXPECT_THROW(plantar::sim::load_pmsm_joint_params(method_path), plantar::sim::ConfigError);

  EXPECT_THROW(plantar::sim::load_pmsm_joint_params((dir / "plantar_no_such.toml").string()),
               plantar::sim::ConfigError);
}

// A d-axis voltage step at standstill: i_d(t) = V/R (1 - exp(-t R / L_d)), and no torque.
TEST_P(PlantTest, VoltageStepFollowsTheRlResponse) {
  const PmsmJointParams p = params();
  PmsmJointPlant plant(p, PmsmJointState{});
  const double step_V = 1.2;
  plant.set_duties(duties_for_alpha_beta(step_V, 0.0, p.inverter.bus_voltage_V));
  const double R = p.motor.phase_resistance_ohm;
  const double tau_s = p.motor.inductance_d_H / R;
  const double period_s = 1.0 / p.inverter.pwm_frequency_Hz;
  for (int k = 1; k <= 200; ++k) {  // 10 ms = ~5 time constants
    plant.advance(period_s);
    const double expected_A = step_V / R * (1.0 - std::exp(-plant.time_s() / tau_s));
    ASSERT_NEAR(plant.state().i_d_A, expected_A, 1e-5 * step_V / R) << "t = " << plant.time_s();
    ASSERT_NEAR(plant.state().i_q_A, 0.0, 1e-9);
  }
  EXPECT_NEAR(plant.output_angle_rad(), 0.0, 1e-12);
}

// Spinning at a held speed with the windings shorted (all duties equal), the dq currents settle
// to i_d = -w² L psi / (R² + w² L²), i_q = -w R psi / (R² + w² L²) (w = electrical speed).
TEST_P(PlantTest, ShortCircuitCurrentsMatchSteadyStatePhasor) {
  PmsmJointParams p = params();
  p.load = {};  // no friction, gravity or link: only the (huge) inertia below holds the speed
  p.load.coulomb_smoothing_rad_s = 1.0;
  p.load.inertia_kgm2 = 1e9;
  const double omega_m = 50.0;  // rad/s at the motor
  PmsmJointPlant plant(p, PmsmJointState{0, 0, 0, omega_m, 25});
  plant.set_duties({0.5, 0.5, 0.5});
  for (int k = 0; k < 1200; ++k) {  // 60 ms, ~30 electrical time constants: transient < 1e-12
    plant.advance(5e-5);
  }
  const double w = p.motor.pole_pairs * omega_m;
  const double R = p.motor.phase_resistance_ohm;
  const double L = p.motor.inductance_d_H;
  const double psi = p.motor.flux_linkage_Wb;
  const double den = R * R + w * w * L * L;
  EXPECT_NEAR(plant.state().i_d_A, -w * w * L * psi / den, 1e-4);  // ~ -97.7 A
  EXPECT_NEAR(plant.state().i_q_A, -w * R * psi / den, 1e-4);      // ~ -56.0 A
}

// Voltage-mode drive through acceleration, gravity, friction and an external torque:
// E_in + E_ext = E_copper + ΔW_magnetic + ΔE_kinetic + ΔE_potential + E_friction within 1 %.
TEST_P(PlantTest, EnergyBalanceHolds) {
  const PmsmJointParams p = params();
  PmsmJointPlant plant(p, PmsmJointState{});
  plant.set_external_torque(-3.0);
  const double period_s = 1.0 / p.inverter.pwm_frequency_Hz;
  const double w0 =
      plant.magnetic_energy_J() + plant.kinetic_energy_J() + plant.potential_energy_J();
  for (int k = 0; k < 6000; ++k) {  // 0.3 s
    const double v_q = k < 3000 ? 4.0 : -2.0;
    plant.set_duties(
        duties_for_dq(0.5, v_q, plant.electrical_angle_rad(), p.inverter.bus_voltage_V));
    plant.advance(period_s);
  }
  const auto& e = plant.energy();
  const double stored =
      plant.magnetic_energy_J() + plant.kinetic_energy_J() + plant.potential_energy_J() - w0;
  const double supplied = e.electrical_in_J + e.external_work_J;
  const double accounted = e.copper_loss_J + stored + e.friction_loss_J;
  ASSERT_GT(e.electrical_in_J, 1.0);                    // the scenario does move energy
  ASSERT_GT(std::abs(plant.output_angle_rad()), 0.01);  // and the link
  EXPECT_NEAR(supplied, accounted, 0.01 * e.electrical_in_J);
  RecordProperty("energy_balance_relative_error",
                 std::to_string(std::abs(supplied - accounted) / e.electrical_in_J));
}

// Coasting (bridge open) while the link is back-driven: no current may flow, so no torque
// brakes it; the link then falls under gravity exactly as the purely mechanical model does.
TEST_P(PlantTest, OpenBridgeCarriesNoCurrent) {
  PmsmJointPlant plant(params(), PmsmJointState{5.0, 5.0, 0.0, 20.0, 25});
  plant.set_bridge_enabled(false);
  for (int k = 0; k < 200; ++k) {  // 10 ms
    plant.advance(5e-5);
    ASSERT_EQ(plant.state().i_d_A, 0.0);
    ASSERT_EQ(plant.state().i_q_A, 0.0);
  }
  EXPECT_EQ(plant.energy().copper_loss_J, 0.0);
  EXPECT_GT(plant.output_velocity_rad_s(), 0.0);  // still moving: nothing braked it electrically
}

TEST_P(PlantTest, RejectsBadStep) {
  PmsmJointPlant plant(params(), PmsmJointState{});
  EXPECT_THROW(plant.advance(0.0), std::invalid_argument);
  EXPECT_THROW(plant.advance(std::nan("")), std::invalid_argument);
}

// The integrators are independent methods: on the same driven trajectory the default one
// (ARKODE, one fixed explicit step per PWM period, from the config) must agree with a tight BDF.
TEST(PmsmJointPlant, IntegratorsAgreeOnADrivenTrajectory) {
  PmsmJointParams bdf = default_params();
  bdf.solver.method = IntegrationMethod::kCvodeBdf;
  bdf.solver.relative_tolerance = 1e-8;
  bdf.solver.absolute_tolerance_current_A = 1e-8;
  const PmsmJointParams erk = default_params();
  ASSERT_EQ(erk.solver.method, IntegrationMethod::kArkodeErk);
  PmsmJointPlant a(bdf, PmsmJointState{});
  PmsmJointPlant b(erk, PmsmJointState{});
  const double bus_V = bdf.inverter.bus_voltage_V;
  for (int k = 0; k < 4000; ++k) {  // 0.2 s; both see the duties computed from plant a
    const PhaseDuties d = duties_for_dq(0.3, 3.0, a.electrical_angle_rad(), bus_V);
    a.set_duties(d);
    b.set_duties(d);
    a.advance(5e-5);
    b.advance(5e-5);
  }
  ASSERT_GT(std::abs(a.output_angle_rad()), 0.01);
  EXPECT_NEAR(a.output_angle_rad(), b.output_angle_rad(), 1e-4 * std::abs(a.output_angle_rad()));
  EXPECT_NEAR(a.output_velocity_rad_s(), b.output_velocity_rad_s(), 1e-3);
  EXPECT_NEAR(a.state().i_q_A, b.state().i_q_A, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    EveryIntegrator, PlantTest,
    ::testing::Values(Integrator{IntegrationMethod::kCvodeBdf, 0, "CvodeBdf"},
                      Integrator{IntegrationMethod::kArkodeErk, 0, "ArkodeErkAdaptive"},
                      Integrator{IntegrationMethod::kArkodeErk, 1, "ArkodeErkFixedStep"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
