// Seed 000's walking pattern generator: C^2 continuity of each foot's ZMP, force boundary
// conditions (zero force at touch-down and lift-off, the shares carry the weight), the ZMP in
// the sole, heel to toe, the COM at rest at the end, and the LIPM linking COM and ZMP.
#include <gtest/gtest.h>

#include <cmath>

#include "plantar/gait/wpg.hpp"

namespace {

using namespace plantar::gait;
using plantar::LegSide;

struct Fixture {
  GaitParams g;
  RobotParams r;
  WpgParams w;
  GaitPlan plan;
  WalkingPatternGenerator wpg;
  Fixture() : plan(make_gait(), r), wpg(plan, w) {}
  static GaitParams make_gait() {
    GaitParams g;
    g.steps = 6;
    return g;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

}  // namespace

TEST(Wpg, FootZmpIsC2ContinuousAcrossPhases) {
  const auto& wpg = fixture().wpg;
  const auto& pieces = wpg.pieces();
  int junctions = 0;
  for (std::size_t p = 0; p + 1 < pieces.size(); ++p) {
    if (pieces[p].footstep != pieces[p + 1].footstep) {
      continue;
    }
    ++junctions;
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector3d a = wpg.piece_zmp(p, axis, pieces[p].t1_s);
      const Eigen::Vector3d b = wpg.piece_zmp(p + 1, axis, pieces[p + 1].t0_s);
      EXPECT_NEAR(a(0), b(0), 1e-9);
      EXPECT_NEAR(a(1), b(1), 1e-7);
      EXPECT_NEAR(a(2), b(2), 1e-5);
    }
  }
  EXPECT_GT(junctions, 10);
}

TEST(Wpg, ForceBoundaryConditionsAndWeight) {
  const Fixture& f = fixture();
  const double mg = f.r.mass_kg * f.r.gravity_mps2;
  const auto& steps = f.plan.footsteps();
  for (std::size_t i = 2; i + 2 < steps.size(); ++i) {  // walking steps: land and lift
    EXPECT_NEAR(f.wpg.share(i, steps[i].land_s), 0.0, 1e-12);
    EXPECT_NEAR(f.wpg.share(i, steps[i].lift_s), 0.0, 1e-12);
    const double h = 1e-4;  // force rate zero too (smoothstep; a linear ramp would give 10/s)
    EXPECT_LT(f.wpg.share(i, steps[i].land_s + h) / h, 1e-3);
    EXPECT_LT(f.wpg.share(i, steps[i].lift_s - h) / h, 1e-3);
  }
  for (double t = 0.003; t < f.plan.duration_s(); t += 0.011) {
    double total = 0;
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      const auto target = f.wpg.target(side, t);
      if (target) {
        total += target->force_N.z();
        EXPECT_GE(target->force_N.z(), 0.0);
      }
    }
    EXPECT_NEAR(total, mg, 1e-6 * mg) << t;
  }
}

TEST(Wpg, ZmpInsideTheSoleAndHeelToToe) {
  const Fixture& f = fixture();
  const auto& steps = f.plan.footsteps();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const LegSide side = steps[i].side;
    for (double t = steps[i].land_s + 1e-3; t < steps[i].lift_s; t += 0.01) {
      const auto target = f.wpg.target(side, t);
      if (!target) {
        continue;
      }
      // The bounds hold at the 10 ms samples; between them the quintic may pass by microns.
      const Eigen::Vector2d off = target->zmp_m - steps[i].xy_m;
      EXPECT_GE(off.x(), -f.r.foot_heel_m - 1e-5);
      EXPECT_LE(off.x(), f.r.foot_toe_m + 1e-5);
      EXPECT_LE(std::abs(off.y()), f.w.foot_half_width_m + 1e-5);
    }
  }
  // Walking steps roll from the heel side to the toe side.
  for (std::size_t i = 3; i + 2 < steps.size(); ++i) {
    const auto first = f.wpg.target(steps[i].side, steps[i].land_s + 0.02);
    const auto last = f.wpg.target(steps[i].side, steps[i].lift_s - 0.02);
    ASSERT_TRUE(first && last);
    EXPECT_GT(last->zmp_m.x() - first->zmp_m.x(), 0.03) << i;
  }
}

TEST(Wpg, ComEndsAtRestAndFollowsTheLipm) {
  const Fixture& f = fixture();
  const double t_end = f.plan.duration_s();
  const auto& steps = f.plan.footsteps();
  const double mid = 0.5 * (steps.back().xy_m.x() + steps[steps.size() - 2].xy_m.x());
  EXPECT_NEAR(f.wpg.com_m(t_end).x(), mid, 1e-6);
  EXPECT_NEAR(f.wpg.com_m(t_end).y(), 0.0, 1e-6);
  const double h = f.w.sample_period_s;
  EXPECT_LT((f.wpg.com_m(t_end) - f.wpg.com_m(t_end - h)).norm() / h, 1e-3);
  // Horizontal force = m c_ddot (finite differences of the pattern's COM).
  const double w2 = f.r.gravity_mps2 / f.r.com_height_m;
  for (double t = 0.5; t < t_end - 0.5; t += 0.37) {
    const Eigen::Vector3d acc =
        (f.wpg.com_m(t + h) - 2 * f.wpg.com_m(t) + f.wpg.com_m(t - h)) / (h * h);
    const Eigen::Vector2d lipm = w2 * (f.wpg.com_m(t).head<2>() - f.wpg.global_zmp_m(t));
    EXPECT_LT((acc.head<2>() - lipm).norm(), 0.15) << t;  // sampled ZOH against the exact ZMP
  }
}

TEST(Wpg, BadParametersThrow) {
  const Fixture& f = fixture();
  WpgParams w;
  w.lambda = 1.5;
  EXPECT_THROW(WalkingPatternGenerator(f.plan, w), GaitError);
  w = WpgParams{};
  w.sample_period_s = 0.2;
  EXPECT_THROW(WalkingPatternGenerator(f.plan, w), GaitError);
}

#include "wpg_stance_reference.hpp"

TEST(Wpg, FeedsTheSoleEstimatorsStanceReference) {
  const Fixture& f = fixture();
  const plantar::test::WpgStanceReference left(f.wpg, LegSide::kLeft);
  const plantar::sole::StanceReference& ref = left;  // what host/sole consumes
  int stance = 0, air = 0;
  for (double t = 0.0; t < f.plan.duration_s(); t += 0.013) {
    const auto a = ref.target(t);
    const auto b = f.wpg.target(LegSide::kLeft, t);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      ++stance;
      EXPECT_EQ(a->force_N, b->force_N);
      EXPECT_EQ(a->zmp_m, b->zmp_m);
    } else {
      ++air;
    }
  }
  EXPECT_GT(stance, 0);
  EXPECT_GT(air, 0);  // the left foot swings
}
