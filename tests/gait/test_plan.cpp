// Gait plan (seed 003 §3.2): the cycle's phases and footsteps, the COM reference against the
// LIPM it comes from, the swing Bezier's endpoint conditions on a planned step, LIPM orbital
// energy (analytic) and the orbital-energy foot placement.
#include <gtest/gtest.h>

#include <cmath>

#include "plantar/common/bezier.hpp"
#include "plantar/common/lipm.hpp"
#include "plantar/gait/plan.hpp"

namespace {

using namespace plantar::gait;
using plantar::LegSide;

GaitPlan default_plan() {
  return GaitPlan(GaitParams{}, RobotParams{});
}

}  // namespace

TEST(GaitPlan, CycleAndFootsteps) {
  const GaitPlan plan = default_plan();
  const GaitParams g;
  ASSERT_EQ(plan.footsteps().size(), static_cast<std::size_t>(g.steps + 2));
  EXPECT_EQ(plan.phase(0.5), GaitPhase::kInitialDoubleSupport);
  EXPECT_EQ(plan.phase(g.initial_double_support_s + 0.2), GaitPhase::kSingleSupport);
  EXPECT_EQ(plan.phase(g.initial_double_support_s + g.single_support_s + 0.05),
            GaitPhase::kDoubleSupport);
  EXPECT_EQ(plan.phase(plan.walk_end_s() + 0.1), GaitPhase::kStopping);
  EXPECT_EQ(plan.phase(plan.duration_s() + 0.1), GaitPhase::kDone);
  // Right swings first; footsteps alternate and advance by one step length.
  const auto& f = plan.footsteps();
  EXPECT_EQ(f[2].side, LegSide::kRight);
  for (std::size_t i = 2; i + 1 < f.size(); ++i) {
    EXPECT_NE(f[i].side, f[i + 1].side);
    EXPECT_NEAR(f[i].xy_m.x(), static_cast<double>(i - 1) * g.step_length_m, 1e-12);
  }
  EXPECT_NEAR(f.back().xy_m.x(), f[f.size() - 2].xy_m.x(), 1e-12);  // stops side by side
  // Exactly one foot swings in single support.
  const double t = g.initial_double_support_s + 3 * (g.single_support_s + g.double_support_s) + 0.2;
  EXPECT_NE(plan.stance(LegSide::kLeft, t) == nullptr, plan.stance(LegSide::kRight, t) == nullptr);
}

TEST(GaitPlan, ComReferenceFollowsLipmAndStartsAndEndsAtRest) {
  const GaitPlan plan = default_plan();
  const RobotParams r;
  const double w2 = r.gravity_mps2 / r.com_height_m;
  const double h = 1e-3;
  for (double t = 0.01; t < plan.duration_s() - 0.01; t += 0.037) {
    const ComReference c = plan.com(t);
    // c_ddot = (g / z_c)(c - zmp) by central differences of the sampled reference.
    const Eigen::Vector3d acc =
        (plan.com(t + h).position_m - 2 * c.position_m + plan.com(t - h).position_m) / (h * h);
    EXPECT_LT((acc.head<2>() - w2 * (c.position_m.head<2>() - c.zmp_m)).norm(), 2e-3) << t;
    EXPECT_LT((c.velocity_mps - (plan.com(t + h).position_m - plan.com(t - h).position_m) / (2 * h))
                  .norm(),
              1e-4);
  }
  EXPECT_LT(plan.com(0).velocity_mps.norm(), 1e-3);
  const ComReference end = plan.com(plan.duration_s());
  EXPECT_LT(end.velocity_mps.norm(), 0.02);
  const auto& f = plan.footsteps();
  EXPECT_NEAR(end.position_m.x(), f.back().xy_m.x(), 0.02);
}

TEST(GaitPlan, SwingBezierOnPlannedStepHasSeedEndpointConditions) {
  const GaitPlan plan = default_plan();
  const GaitParams g;
  const double t = g.initial_double_support_s + 0.1;
  const auto sw = plan.swing(LegSide::kRight, t);
  ASSERT_TRUE(sw.has_value());
  const Eigen::Vector3d a(sw->from->xy_m.x(), sw->from->xy_m.y(), 0.0);
  const Eigen::Vector3d b(sw->to->xy_m.x(), sw->to->xy_m.y(), 0.0);
  plantar::SwingBezier6<double> curve;
  ASSERT_TRUE(curve.configure(a, b, g.step_height_m, sw->land_s - sw->lift_s));
  const auto s0 = curve.sample(0.0);
  const auto s1 = curve.sample(curve.duration_s());
  EXPECT_LT((s0.position_m - a).norm(), 1e-12);
  EXPECT_LT((s1.position_m - b).norm(), 1e-12);
  EXPECT_LT(s0.velocity_mps.norm() + s1.velocity_mps.norm(), 1e-12);
  EXPECT_LT(s0.acceleration_mps2.norm() + s1.acceleration_mps2.norm(), 1e-9);
  EXPECT_NEAR(curve.sample(0.5 * curve.duration_s()).position_m.z(), g.step_height_m, 1e-12);
  EXPECT_NEAR((b - a).x(), 2 * g.step_length_m - g.step_length_m, 1e-12);  // first step: one length
}

TEST(GaitPlan, LipmOrbitalEnergyIsConservedAnalytically) {
  const plantar::Lipm<double> lipm(0.9, 9.81);
  const plantar::LipmAxisState<double> s0{-0.08, 0.45};
  const double e0 = lipm.orbital_energy(s0);
  for (double t = 0.0; t < 1.0; t += 0.05) {
    const auto s = lipm.propagate(s0, t);
    EXPECT_NEAR(lipm.orbital_energy(s), e0, 1e-12 * (1 + std::abs(e0)));
  }
}

TEST(GaitPlan, OrbitalEnergyFootPlacementInvertsTheSeedFormula) {
  const plantar::Lipm<double> lipm(0.9, 9.81);
  for (const double s : {0.1, 0.15, 0.3}) {
    for (const double de : {-0.05, 0.0, 0.03}) {
      const auto xf = lipm.exchange_position(s, 0.1, 0.1 + de);
      ASSERT_TRUE(xf.valid);
      const auto step =
          orbital_energy_step_length(xf.exchange_position_m, 0.1, 0.1 + de, 0.9, 9.81);
      ASSERT_TRUE(step.has_value());
      if (*step > xf.exchange_position_m + 1e-12 && s > xf.exchange_position_m) {
        EXPECT_NEAR(*step, s, 1e-9);
      }
    }
  }
  EXPECT_FALSE(orbital_energy_step_length(0.01, 0.0, 1.0, 0.9, 9.81).has_value());
  EXPECT_FALSE(orbital_energy_step_length(NAN, 0.0, 1.0, 0.9, 9.81).has_value());
}

TEST(GaitPlan, BadParametersThrow) {
  GaitParams g;
  g.steps = 1;
  EXPECT_THROW(GaitPlan(g, RobotParams{}), GaitError);
  g = GaitParams{};
  g.double_support_s = 0;
  EXPECT_THROW(GaitPlan(g, RobotParams{}), GaitError);
}
