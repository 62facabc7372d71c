// Built-in stance profile (the estimator's input until the walking pattern generator exists)
// and the swing-phase ankle interpolation.
#include <gtest/gtest.h>

#include <cmath>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/walk.hpp"

namespace {

using namespace plantar::sole;

TEST(HeelToToeWalk, TenAlternatingStepsOverHalfAMetre) {
  const HeelToToeWalk walk(WalkParams{});
  const auto& steps = walk.footsteps();
  ASSERT_EQ(steps.size(), 11u);
  for (std::size_t k = 1; k < steps.size(); ++k) {
    EXPECT_NE(steps[k].foot, steps[k - 1].foot);
    EXPECT_NEAR(steps[k].land_s - steps[k - 1].land_s, 0.8, 1e-12);
    EXPECT_NEAR(steps[k].position_m.x() - steps[k - 1].position_m.x(), 0.05, 1e-12);
  }
  EXPECT_NEAR(steps.back().position_m.x(), 0.5, 1e-12);
  EXPECT_GT(walk.duration_s(), 10 * 0.8);
}

// The two feet share the weight: their normal forces add up to m g whenever both are counted
// in contact, and never exceed it.
TEST(HeelToToeWalk, FeetShareTheWeightAndTheZmpRollsHeelToToe) {
  const WalkParams p;
  const HeelToToeWalk walk(p);
  const double weight = p.body_mass_kg * p.gravity_mps2;
  for (double t = 0.81; t < walk.duration_s() - 1.0; t += 0.0037) {
    const auto left = walk.reference(Foot::kLeft).target(t);
    const auto right = walk.reference(Foot::kRight).target(t);
    ASSERT_TRUE(left || right) << t;
    const double total = (left ? left->force_N.z() : 0) + (right ? right->force_N.z() : 0);
    EXPECT_LE(total, weight * (1 + 1e-12));
    EXPECT_GE(total, weight * (1 - p.min_force_ratio));
    if (left && right) {
      EXPECT_NEAR(total, weight, 1e-9 * weight);
    }
  }
  const Footstep& step = walk.footsteps()[3];
  const auto first = walk.target(step, step.land_s + 0.04);
  const auto middle = walk.target(step, 0.5 * (step.land_s + step.takeoff_s));
  const auto last = walk.target(step, step.takeoff_s - 0.04);
  ASSERT_TRUE(first && middle && last);
  EXPECT_NEAR(first->zmp_m.x() - step.position_m.x(), p.zmp_heel_m, 1e-3);
  EXPECT_NEAR(last->zmp_m.x() - step.position_m.x(), p.zmp_toe_m, 1e-3);
  EXPECT_NEAR(middle->force_N.z(), weight, 1e-9);
  EXPECT_LT(first->force_N.x(), 0) << "braking at heel strike";
  EXPECT_GT(last->force_N.x(), 0) << "push-off at the toe";
  EXPECT_FALSE(walk.target(step, step.takeoff_s + 0.01));
  EXPECT_FALSE(walk.target(step, step.land_s + 1e-4)) << "below min_force_ratio: in the air";
}

TEST(HeelToToeWalk, RejectsInconsistentTiming) {
  WalkParams p;
  p.double_support_s = p.step_period_s;
  EXPECT_THROW(HeelToToeWalk{p}, SoleError);
}

TEST(Swing, MatchesTakeOffAndLandingAndClearsTheGround) {
  AnkleState a, b;
  a.position_m = Eigen::Vector3d(0.0, 0.1, 0.09);
  a.velocity_mps = Eigen::Vector3d(0.2, 0.0, 0.05);
  a.acceleration_mps2 = Eigen::Vector3d(1.0, 0.0, 0.3);
  a.rpy_rad = Eigen::Vector3d(0.001, 0.02, 0.0);
  a.rpy_rate_rad_s = Eigen::Vector3d(0.0, 0.1, 0.0);
  b.position_m = Eigen::Vector3d(0.1, 0.1, 0.0885);
  b.velocity_mps = Eigen::Vector3d(0.0, 0.0, -0.02);
  b.rpy_rad = Eigen::Vector3d(0.0, -0.01, 0.0);
  const SwingTrajectory swing(a, b, 0.6, 0.05);
  const AnkleState s0 = swing.at(0.0), s1 = swing.at(0.6);
  for (const auto& [got, want] : {std::pair{s0, a}, std::pair{s1, b}}) {
    EXPECT_LT((got.position_m - want.position_m).norm(), 1e-12);
    EXPECT_LT((got.velocity_mps - want.velocity_mps).norm(), 1e-12);
    EXPECT_LT((got.acceleration_mps2 - want.acceleration_mps2).norm(), 1e-9);
    EXPECT_LT((got.rpy_rad - want.rpy_rad).norm(), 1e-12);
    EXPECT_LT((got.rpy_rate_rad_s - want.rpy_rate_rad_s).norm(), 1e-12);
  }
  EXPECT_NEAR(swing.at(0.3).position_m.z(), 0.09 + 0.05, 1e-12);
  EXPECT_NEAR(swing.at(0.3).velocity_mps.z(), 0.0, 1e-12);
  // C2 at the apex: both pieces meet at rest with zero acceleration.
  EXPECT_NEAR(swing.at(0.3 - 1e-7).velocity_mps.z(), swing.at(0.3 + 1e-7).velocity_mps.z(), 1e-6);
  for (double t = 0; t <= 0.6; t += 0.01) {
    EXPECT_GT(swing.at(t).position_m.z(), 0.088);
  }
  EXPECT_THROW(SwingTrajectory(a, b, 0.0, 0.05), SoleError);
  EXPECT_THROW(SwingTrajectory(a, b, 0.6, -0.01), SoleError);
}

}  // namespace
