// Seed 003's 4-DOF leg: the §2.1 closed-form FK against the D-H chain product, analytic IK of
// (0.3, 0, -0.8) m against numerical IK (1e-6), unreachable and non-finite targets.
#include <cmath>
#include <cstdint>
#include <limits>

#include "plantar/common/leg4.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using V3 = Eigen::Vector3d;
using V4 = Eigen::Vector4d;
using plantar::KneeBranch;

using Rng = plantar::test::XorShift64Star;

const V3 kTarget(0.3, 0.0, -0.8);  // seed 003 §2.4, m

double angle_diff(double a, double b) {
  return std::atan2(std::sin(a - b), std::cos(a - b));
}

}  // namespace

PT_TEST(Leg4, ClosedFormFkEqualsDhChainProduct) {
  const plantar::Leg4<double> leg;
  Rng rng{11};
  for (int i = 0; i < 50; ++i) {
    const V4 q(rng.uniform(-3.1, 3.1), rng.uniform(-3.1, 3.1), rng.uniform(-3.1, 3.1),
               rng.uniform(-3.1, 3.1));
    PT_EXPECT_NEAR((leg.foot_position(q) - leg.foot_position_closed_form(q)).norm(), 0.0, 1e-15);
  }
}

PT_TEST(Leg4, ChainJacobianMatchesClosedFormDerivative) {
  const plantar::Leg4<double> leg;
  const V4 q(-1.7, -0.4, 0.9, -0.5);
  const Eigen::Matrix<double, 6, 4> jac = leg.chain().jacobian(q);
  const double h = 1e-6;
  for (int i = 0; i < 4; ++i) {
    const V4 dq = V4::Unit(i) * h;
    const V3 fd =
        (leg.foot_position_closed_form(q + dq) - leg.foot_position_closed_form(q - dq)) / (2 * h);
    PT_EXPECT_NEAR((jac.col(i).head<3>() - fd).norm(), 0.0, 1e-9);
  }
  PT_EXPECT_NEAR(jac.col(3).head<3>().norm(), 0.0, 1e-15);  // the ankle does not move the ankle
}

PT_TEST(Leg4, AnalyticIkReachesSeedTarget) {
  const plantar::Leg4<double> leg;
  for (KneeBranch knee : {KneeBranch::kPositive, KneeBranch::kNegative}) {
    const auto ik = leg.analytic_ik(kTarget, knee);
    PT_ASSERT_TRUE(ik.ok());
    PT_EXPECT_NEAR((leg.foot_position_closed_form(ik.q_rad) - kTarget).norm(), 0.0, 1e-15);
    PT_EXPECT_NEAR((leg.foot_position(ik.q_rad) - kTarget).norm(), 0.0, 1e-15);
    PT_EXPECT_NEAR(ik.q_rad(3), -ik.q_rad(1) - ik.q_rad(2), 1e-15);
    // Hand check of the knee: cos(theta3) = (R^2 + x^2 - l2^2 - l3^2)/(2 l2 l3) with
    // R^2 = (y-d)^2 + (z+h)^2 - l1^2 = 0.01 + 0.4225 - 0.0025 = 0.43: (0.43 + 0.09 - 0.41)/0.4.
    PT_EXPECT_NEAR(std::cos(ik.q_rad(2)), 0.275, 1e-15);
    PT_EXPECT_EQ(ik.q_rad(2) > 0.0, knee == KneeBranch::kPositive);
  }
}

PT_TEST(Leg4, NumericIkAgreesWithAnalytic) {
  const plantar::Leg4<double> leg;
  for (KneeBranch knee : {KneeBranch::kPositive, KneeBranch::kNegative}) {
    const auto ana = leg.analytic_ik(kTarget, knee);
    PT_ASSERT_TRUE(ana.ok());
    const V4 q0 = ana.q_rad + V4(0.15, -0.2, 0.2, 0.0);
    const auto num = leg.numeric_ik(kTarget, q0);
    PT_EXPECT_TRUE(num.converged);
    PT_EXPECT_LE(num.residual, 1e-10);
    for (int i = 0; i < 4; ++i) {
      PT_EXPECT_NEAR(angle_diff(num.q(i), ana.q_rad(i)), 0.0, 1e-6);  // issue 3: 1e-6
    }
    PT_EXPECT_NEAR((leg.foot_position(num.q) - leg.foot_position(ana.q_rad)).norm(), 0.0, 1e-10);
  }
}

PT_TEST(Leg4, NumericIkFromStandingPose) {
  // Standing straight (theta1 = -90 deg in the seed's angles) with a slightly bent knee.
  const plantar::Leg4<double> leg;
  const auto num = leg.numeric_ik(kTarget, V4(-1.5708, 0.0, 0.2, -0.2));
  PT_ASSERT_TRUE(num.converged);
  PT_EXPECT_NEAR((leg.foot_position_closed_form(num.q) - kTarget).norm(), 0.0, 1e-10);
  const auto ana =
      leg.analytic_ik(kTarget, num.q(2) > 0 ? KneeBranch::kPositive : KneeBranch::kNegative);
  for (int i = 0; i < 4; ++i) {
    PT_EXPECT_NEAR(angle_diff(num.q(i), ana.q_rad(i)), 0.0, 1e-6);
  }
}

PT_TEST(Leg4, AnkleKeepsSoleParallel) {
  // With theta4 = -theta2 - theta3 the foot frame's orientation depends on theta1 only.
  const plantar::Leg4<double> leg;
  const auto ik = leg.analytic_ik(kTarget, KneeBranch::kPositive);
  const auto foot = leg.chain().forward(ik.q_rad);
  const auto flat = leg.chain().forward(V4(ik.q_rad(0), 0.0, 0.0, 0.0));
  PT_EXPECT_NEAR((foot.linear() - flat.linear()).norm(), 0.0, 1e-15);
}

PT_TEST(Leg4, UnreachableTargetGivesClosestSolution) {
  // The foot reaches a shell about the hip point (0, d, -h) of outer radius
  // sqrt((l2 + l3)^2 + l1^2) = sqrt(0.8125) m (stretched leg, offset l1 across). (0, 0.1, -1.2)
  // is 1.05 m below the hip point, so the closest foot position is 1.05 - sqrt(0.8125) away.
  const plantar::Leg4<double> leg;
  const V3 far(0.0, 0.1, -1.2);
  const double closest = 1.05 - std::sqrt(0.8125);
  const auto ana = leg.analytic_ik(far, KneeBranch::kPositive);
  PT_EXPECT_TRUE(ana.status == plantar::Leg4IkStatus::kUnreachable);
  PT_EXPECT_NEAR((leg.foot_position(ana.q_rad) - far).norm(), closest, 1e-12);
  const auto num = leg.numeric_ik(far, V4(-1.5708, 0.0, 0.3, -0.3));
  PT_EXPECT_FALSE(num.converged);
  PT_EXPECT_TRUE(num.q.allFinite());
  PT_EXPECT_NEAR(num.residual, closest, 1e-6);
  // No sampled configuration does better than the returned one.
  Rng rng{5};
  double best_sampled = 1e9;
  const int samples = plantar::test::kOnMcu ? 300 : 3000;
  for (int i = 0; i < samples; ++i) {
    const V4 q(rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2), 0.0);
    best_sampled = std::fmin(best_sampled, (leg.foot_position_closed_form(q) - far).norm());
  }
  PT_EXPECT_GE(best_sampled, closest - 1e-12);
}

PT_TEST(Leg4, TooCloseTargetGivesClosestSolution) {
  // A target at the hip point itself is inside the inner shell radius
  // sqrt((l3 - l2)^2 + l1^2) = sqrt(0.0125) m: the closest reachable points are that far.
  const plantar::Leg4<double> leg;
  const V3 hip(0.0, 0.1, -0.15);
  const auto ana = leg.analytic_ik(hip, KneeBranch::kNegative);
  PT_EXPECT_TRUE(ana.status == plantar::Leg4IkStatus::kUnreachable);
  PT_EXPECT_NEAR((leg.foot_position(ana.q_rad) - hip).norm(), std::sqrt(0.0125), 1e-12);
}

PT_TEST(Leg4, NonFiniteTargetIsFlagged) {
  const plantar::Leg4<double> leg;
  const V3 bad(std::numeric_limits<double>::quiet_NaN(), 0, -0.8);
  const auto ana = leg.analytic_ik(bad, KneeBranch::kPositive);
  PT_EXPECT_TRUE(ana.status == plantar::Leg4IkStatus::kNonFiniteInput);
  PT_EXPECT_TRUE(ana.q_rad.allFinite());
  const auto num = leg.numeric_ik(bad, V4(-1.5, 0, 0.3, -0.3));
  PT_EXPECT_TRUE(num.status == plantar::IkStatus::kNonFiniteInput);
  PT_EXPECT_TRUE(num.q.allFinite());
}

PT_TEST(Leg4, FloatAnalyticAndNumericIk) {
  const plantar::Leg4<float> leg;
  const Eigen::Vector3f target(0.3F, 0.0F, -0.8F);
  const auto ana = leg.analytic_ik(target, KneeBranch::kPositive);
  PT_ASSERT_TRUE(ana.ok());
  PT_EXPECT_NEAR((leg.foot_position(ana.q_rad) - target).norm(), 0.0, 1e-6);
  const auto num = leg.numeric_ik(target, ana.q_rad + Eigen::Vector4f(0.1F, -0.1F, 0.1F, 0.0F));
  PT_EXPECT_TRUE(num.converged);
  PT_EXPECT_NEAR((leg.foot_position(num.q) - target).norm(), 0.0, 1e-5);
}
