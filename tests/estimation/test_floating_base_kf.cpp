// Algebra checks of the floating-base KF. The inputs come from the same leg kinematics the filter
// uses (a unit check, not evidence of accuracy: that is measured on the MuJoCo twin). Expected
// values are the trajectories the inputs were generated from.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "plantar/estimation/floating_base_kf.hpp"

namespace plantar::estimation {
namespace {

constexpr double kG = 9.81;
constexpr double kDt = 1e-3;

// Joint angles that put the ankles at the given world points from a trunk at `base` (R = I).
std::array<Eigen::Vector4d, 2> legs_at(const BipedLegs<double>& legs, const Eigen::Vector3d& base,
                                       const std::array<Eigen::Vector3d, 2>& feet) {
  std::array<Eigen::Vector4d, 2> q;
  for (int leg = 0; leg < 2; ++leg) {
    const LegSide side = leg == 0 ? LegSide::kLeft : LegSide::kRight;
    const auto ik = legs.ik(side, feet[leg] - base, KneeBranch::kPositive);
    EXPECT_TRUE(ik.ok());
    q[leg] = ik.q_rad;
  }
  return q;
}

struct Walk {  // the trunk moving at a constant velocity over feet fixed on the ground
  Eigen::Vector3d base0{0, 0, 0.85};
  Eigen::Vector3d velocity{0.3, 0.05, 0};
  std::array<Eigen::Vector3d, 2> feet{Eigen::Vector3d(0.05, 0.15, 0), Eigen::Vector3d(0.05, -0.15, 0)};
  Eigen::Vector3d base(double t) const { return base0 + velocity * t; }
};

FloatingBaseInput input_at(const BipedLegs<double>& legs, const Walk& w, double t, std::mt19937& rng,
                           double accel_sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  FloatingBaseInput in;
  in.t_s = t;
  in.q_rad = legs_at(legs, w.base(t), w.feet);
  const auto q_next = legs_at(legs, w.base(t + 1e-6), w.feet);
  for (int leg = 0; leg < 2; ++leg) {
    in.qd_rad_s[leg] = (q_next[leg] - in.q_rad[leg]) / 1e-6;
  }
  in.accel_body_mps2 = Eigen::Vector3d(accel_sigma * n(rng), accel_sigma * n(rng), kG + accel_sigma * n(rng));
  return in;
}

TEST(FloatingBaseKf, InitialisesTheTrunkAboveTheFeet) {
  const BipedLegs<double> legs;
  Walk w;
  std::mt19937 rng(1);
  FloatingBaseKf kf;
  ASSERT_TRUE(kf.initialise(input_at(legs, w, 0, rng, 0), Eigen::Vector2d(0, 0)));
  // Feet's mean x-y at the origin: the trunk then sits at -mean(feet) + base's offset to it.
  EXPECT_NEAR(kf.estimate().position_m.z(), 0.85, 1e-9);
  EXPECT_NEAR(kf.estimate().position_m.x(), -0.05, 1e-9);
  EXPECT_NEAR(kf.estimate().foot_m[0].z(), 0.0, 1e-9);
  EXPECT_TRUE(kf.estimate().valid);
}

TEST(FloatingBaseKf, TracksTheTrunkVelocityOverFixedFeet) {
  const BipedLegs<double> legs;
  Walk w;
  std::mt19937 rng(2);
  FloatingBaseKf kf;
  FloatingBaseInput first = input_at(legs, w, 0, rng, 0);
  ASSERT_TRUE(kf.initialise(first, Eigen::Vector2d(0, 0)));
  for (int k = 1; k <= 1000; ++k) {
    ASSERT_TRUE(kf.update(input_at(legs, w, k * kDt, rng, 0.2)));
  }
  // A constant velocity with zero acceleration: the kinematic velocity rows carry it.
  EXPECT_NEAR(kf.estimate().velocity_mps.x(), 0.3, 0.01);
  EXPECT_NEAR(kf.estimate().velocity_mps.y(), 0.05, 0.01);
  EXPECT_NEAR(kf.estimate().velocity_mps.z(), 0.0, 0.01);
  // Displacement over 1 s, relative to the initialised position (-0.05, 0, 0.85).
  EXPECT_NEAR(kf.estimate().position_m.x(), -0.05 + 0.3, 0.01);
  EXPECT_NEAR(kf.estimate().position_m.z(), 0.85, 0.005);
  EXPECT_EQ(kf.counters().refused_inputs, 0u);
}

TEST(FloatingBaseKf, ASwingingFootDoesNotDragTheTrunk) {
  const BipedLegs<double> legs;
  Walk w;
  w.velocity = Eigen::Vector3d(0.2, 0, 0);
  std::mt19937 rng(3);
  FloatingBaseKf kf;
  ASSERT_TRUE(kf.initialise(input_at(legs, w, 0, rng, 0)));
  for (int k = 1; k <= 600; ++k) {
    const double t = k * kDt;
    // The right foot swings forward and up; the left stays.
    Walk swing = w;
    swing.feet[1] = w.feet[1] + Eigen::Vector3d(0.5 * t, 0, 0.05 * std::sin(M_PI * t / 0.6));
    FloatingBaseInput in = input_at(legs, swing, t, rng, 0.1);
    in.contact = {true, false};
    ASSERT_TRUE(kf.update(in));
  }
  EXPECT_NEAR(kf.estimate().velocity_mps.x(), 0.2, 0.02);
  EXPECT_NEAR(kf.estimate().velocity_mps.z(), 0.0, 0.02);
}

TEST(FloatingBaseKf, RefusesNonFiniteInputAndKeepsItsState) {
  const BipedLegs<double> legs;
  Walk w;
  std::mt19937 rng(4);
  FloatingBaseKf kf;
  ASSERT_TRUE(kf.initialise(input_at(legs, w, 0, rng, 0)));
  ASSERT_TRUE(kf.update(input_at(legs, w, kDt, rng, 0)));
  const FloatingBaseEstimate before = kf.estimate();
  FloatingBaseInput bad = input_at(legs, w, 2 * kDt, rng, 0);
  bad.q_rad[1](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(kf.update(bad));
  bad = input_at(legs, w, 2 * kDt, rng, 0);
  bad.gyro_body_rad_s.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(kf.update(bad));
  EXPECT_FALSE(kf.update(input_at(legs, w, 0.5 * kDt, rng, 0)));  // time going back
  EXPECT_EQ(kf.counters().refused_inputs, 3u);
  EXPECT_EQ(kf.estimate().position_m, before.position_m);
  EXPECT_TRUE(kf.estimate().valid);
  FloatingBaseKf fresh;
  EXPECT_FALSE(fresh.update(input_at(legs, w, kDt, rng, 0)));  // not initialised
}

}  // namespace
}  // namespace plantar::estimation
