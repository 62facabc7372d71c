// The joint plant's optional imperfections (issue 26) against closed forms: the two-mass shaft's
// natural frequency, free travel through the backlash gap, the cogging spring's small-signal
// frequency, the ripple's torque, the hot winding's RL decay, the encoder delay; and the range
// checks, which name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "plantar/sim/joint_sensors.hpp"
#include "plantar/sim/pmsm_joint_plant.hpp"

namespace {

using plantar::sim::ConfigError;
using plantar::sim::PmsmJointParams;
using plantar::sim::PmsmJointPlant;
using plantar::sim::PmsmJointState;

constexpr double kPi = 3.14159265358979323846;

// No gravity, no friction, open bridge: only the effect under test acts on the mechanics.
PmsmJointParams frictionless() {
  PmsmJointParams p =
      plantar::sim::load_pmsm_joint_params(plantar::sim::default_joint_config_path());
  p.load.gravity_torque_Nm = 0;
  p.load.viscous_Nms_per_rad = 0;
  p.load.coulomb_Nm = 0;
  p.solver.method = plantar::sim::IntegrationMethod::kCvodeBdf;
  return p;
}

// Time between the first and the last upward zero crossing of f over n_steps of dt, divided by
// the number of periods between them.
template <typename F>
double measured_period_s(PmsmJointPlant& plant, double dt, int n_steps, F f) {
  double previous = f(plant), first = -1, last = -1;
  int periods = -1;
  for (int k = 0; k < n_steps; ++k) {
    plant.advance(dt);
    const double now = f(plant);
    if (previous < 0 && now >= 0) {
      const double t = plant.time_s() - dt * now / (now - previous);
      if (first < 0) first = t;
      last = t;
      ++periods;
    }
    previous = now;
  }
  return periods > 0 ? (last - first) / periods : -1;
}

// A constant torque tau on the link of the free two-mass system: the deflection
// d = gear - link obeys d'' = -w^2 d - tau / J_link, w^2 = k (1/J_motor + 1/J_link), so it swings
// around d_eq = -tau J_motor / (k (J_motor + J_link)) at w.
TEST(JointImperfections, CompliantShaftOscillatesAtTheTwoMassFrequency) {
  PmsmJointParams p = frictionless();
  const double k = 1e4, tau = 5.0;
  p.imperfections.shaft_stiffness_Nm_per_rad = k;
  PmsmJointPlant plant(p, PmsmJointState{});
  plant.set_bridge_enabled(false);
  plant.set_external_torque(tau);
  const double j_motor = p.motor.rotor_inertia_kgm2 * p.gear_ratio * p.gear_ratio;
  const double j_link = p.load.inertia_kgm2;
  const double omega = std::sqrt(k * (1 / j_motor + 1 / j_link));
  const double d_eq = -tau * j_motor / (k * (j_motor + j_link));
  const double expected = 2 * kPi / omega;
  const double period = measured_period_s(plant, 1e-5, 20000, [&](const PmsmJointPlant& pl) {
    return pl.state().theta_motor_rad / p.gear_ratio - pl.output_angle_rad() - d_eq;
  });
  EXPECT_NEAR(period, expected, 1e-3 * expected);
}

TEST(JointImperfections, LinkTravelsFreelyInsideTheBacklashGap) {
  PmsmJointParams p = frictionless();
  p.imperfections.shaft_stiffness_Nm_per_rad = 1e5;
  p.imperfections.backlash_rad = 0.01;
  PmsmJointPlant plant(p, PmsmJointState{});
  plant.set_bridge_enabled(false);
  plant.set_external_torque(2.0);  // on the link only: inside the gap the link alone accelerates
  const double t = 0.05;
  plant.advance(t);
  const double q_free = 2.0 * t * t / (2 * p.load.inertia_kgm2);
  ASSERT_LT(q_free, 0.005);  // still inside the half gap
  EXPECT_NEAR(plant.output_angle_rad(), q_free, 1e-6 * q_free + 1e-10);
  EXPECT_NEAR(plant.state().theta_motor_rad, 0.0, 1e-12);  // the motor never felt it
}

TEST(JointImperfections, CoggingIsASpringOfStiffnessAnNearItsEquilibrium) {
  PmsmJointParams p = frictionless();
  p.imperfections.cogging_torque_Nm = 0.05;
  p.imperfections.cogging_periods_per_rev = 168;
  // tau = A sin(n theta): equilibria where the slope is negative, at theta = pi / n.
  const double theta0 = kPi / 168;
  PmsmJointPlant plant(p, PmsmJointState{0, 0, theta0 + 1e-5, 0, 25});
  plant.set_bridge_enabled(false);
  const double j_motor_side = p.output_inertia_kgm2() / (p.gear_ratio * p.gear_ratio);
  const double expected = 2 * kPi / std::sqrt(0.05 * 168 / j_motor_side);
  const double period = measured_period_s(
      plant, expected / 200, 2000, [&](const PmsmJointPlant& pl) { return pl.state().theta_motor_rad - theta0; });
  EXPECT_NEAR(period, expected, 2e-3 * expected);
}

TEST(JointImperfections, RippleScalesTheTorqueByTheSixthHarmonic) {
  PmsmJointParams p = frictionless();
  p.imperfections.torque_ripple_fraction = 0.03;
  const double theta_m = 0.01;
  PmsmJointPlant plant(p, PmsmJointState{0, 5.0, theta_m, 0, 25});
  const double kt = 1.5 * p.motor.pole_pairs * p.motor.flux_linkage_Wb;
  EXPECT_NEAR(plant.electromagnetic_torque_Nm(),
              kt * 5.0 * (1 + 0.03 * std::sin(6 * p.motor.pole_pairs * theta_m)), 1e-12);
}

TEST(JointImperfections, HotWindingDecaysWithTheRaisedResistance) {
  PmsmJointParams p = frictionless();
  p.imperfections.resistance_tempco_per_K = 0.00393;
  p.imperfections.resistance_reference_C = 25;
  p.thermal.thermal_time_constant_s = 1e6;  // the winding keeps its 90 C over the test
  PmsmJointPlant plant(p, PmsmJointState{0, 4.0, 0, 0, 90});
  plant.set_rotor_locked(true);  // no back-EMF: v = 0 from equal duties, di/dt = -R i / L
  plant.set_duties({0.5, 0.5, 0.5});
  const double R = p.motor.phase_resistance_ohm * (1 + 0.00393 * 65);
  const double t = p.motor.inductance_q_H / p.motor.phase_resistance_ohm;
  plant.advance(t);
  EXPECT_NEAR(plant.state().i_q_A, 4.0 * std::exp(-R * t / p.motor.inductance_q_H), 1e-4);
}

TEST(JointImperfections, EncodersReadTheAnglesOfDelayPeriodsAgo) {
  PmsmJointParams p = frictionless();
  p.sensors.encoder_delay_periods = 3;
  PmsmJointPlant plant(p, PmsmJointState{0, 0, 0, 20.0, 25});  // spinning freely
  plant.set_bridge_enabled(false);
  plantar::sim::JointSensorModel sensors(p.sensors, 1);
  std::vector<std::uint32_t> truth;
  const double counts_per_rad = std::ldexp(1.0, p.sensors.motor_encoder_bits) / (2 * kPi);
  for (int k = 0; k < 10; ++k) {
    truth.push_back(static_cast<std::uint32_t>(std::floor(plant.state().theta_motor_rad * counts_per_rad)));
    const auto r = sensors.read(plant, 48.0);
    if (k >= 3) {
      EXPECT_EQ(r.motor_encoder_counts, truth[static_cast<std::size_t>(k - 3)]) << k;
    }
    plant.advance(1.0 / p.inverter.pwm_frequency_Hz);
  }
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(JointImperfections, BadValuesNameTheirKey) {
  const auto bad = [](auto mutate) {
    PmsmJointParams p = frictionless();
    mutate(p);
    return message_of([&] { PmsmJointPlant plant(p, PmsmJointState{}); });
  };
  EXPECT_NE(bad([](PmsmJointParams& p) { p.imperfections.shaft_stiffness_Nm_per_rad = -1; })
                .find("gear.shaft_stiffness_Nm_per_rad"),
            std::string::npos);
  EXPECT_NE(bad([](PmsmJointParams& p) { p.imperfections.backlash_rad = 0.001; })
                .find("gear.backlash_rad"),
            std::string::npos);  // a gap without a compliant shaft
  EXPECT_NE(bad([](PmsmJointParams& p) { p.imperfections.torque_ripple_fraction = NAN; })
                .find("motor.torque_ripple_fraction"),
            std::string::npos);
  EXPECT_NE(bad([](PmsmJointParams& p) {
              p.imperfections.cogging_torque_Nm = 0.1;
              p.imperfections.cogging_periods_per_rev = 0;
            }).find("motor.cogging_periods_per_rev"),
            std::string::npos);
  EXPECT_NE(bad([](PmsmJointParams& p) { p.imperfections.resistance_tempco_per_K = 0.5; })
                .find("motor.resistance_tempco_per_K"),
            std::string::npos);
  PmsmJointParams p = frictionless();
  p.sensors.encoder_delay_periods = 101;
  EXPECT_NE(message_of([&] { plantar::sim::JointSensorModel s(p.sensors, 1); })
                .find("sensors.encoder_delay_periods"),
            std::string::npos);
}

TEST(JointImperfections, TheLoaderReadsAndChecksTheOptionalKeys) {
  std::ifstream in(plantar::sim::default_joint_config_path());
  std::stringstream text;
  text << in.rdbuf();
  const auto with = [&](const std::string& gear_line) {
    std::string s = text.str();
    s.replace(s.find("ratio = 36.0"), 12, "ratio = 36.0\n" + gear_line);
    const auto path = std::filesystem::temp_directory_path() / "plantar_joint_imperfections.toml";
    std::ofstream(path) << s;
    return path.string();
  };
  const PmsmJointParams ok = plantar::sim::load_pmsm_joint_params(
      with("shaft_stiffness_Nm_per_rad = 2e4\nbacklash_rad = 0.003"));
  EXPECT_EQ(ok.imperfections.shaft_stiffness_Nm_per_rad, 2e4);
  EXPECT_EQ(ok.imperfections.backlash_rad, 0.003);
  const std::string path = with("shaft_stiffness_Nm_per_rad = 2e4\nbacklash_rad = 0.3");
  const std::string m = message_of([&] { plantar::sim::load_pmsm_joint_params(path); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("gear.backlash_rad"), std::string::npos) << m;
  // The repository's file leaves every effect off.
  const PmsmJointParams repo =
      plantar::sim::load_pmsm_joint_params(plantar::sim::default_joint_config_path());
  EXPECT_FALSE(repo.imperfections.compliant());
  EXPECT_EQ(repo.imperfections.cogging_torque_Nm, 0.0);
  EXPECT_EQ(repo.sensors.encoder_delay_periods, 0);
}

}  // namespace
