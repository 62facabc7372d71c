// ZMP of pressure distributions against closed-form integrals and a moment balance; convex hull
// and signed stability margin against hand-computed polygons.
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

#include "plantar/common/zmp.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

using Rng = plantar::test::XorShift64Star;

using Poly = plantar::ConvexPolygon<double, 16>;

plantar::HullStatus hull_of(const std::span<const V2>& pts, Poly& hull) {
  return plantar::convex_hull<double, 16>(pts, hull);
}

double shoelace_area(const plantar::ConvexPolygon<double, 16>& poly) {
  double a = 0.0;
  for (int i = 0; i < poly.count; ++i) {
    const V2& p = poly.vertices[static_cast<std::size_t>(i)];
    const V2& q = poly.vertices[static_cast<std::size_t>((i + 1) % poly.count)];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;  // > 0 for counter-clockwise
}

}  // namespace

PT_TEST(Zmp, TwoDLinearPressureMatchesIntegral) {
  // rho(xi) = xi - x1 on [x1, x2] (heel-to-toe ramp): the integral gives x1 + 2L/3. Sampled
  // by the midpoint rule with N cells, sum xi rho h is short of the integral by L h^2 / 12
  // (error term -(b - a) h^2 f''/24, f'' = 2) while sum rho h is exact, so the discrete ZMP is
  // x1 + 2L/3 - h^2/(6L).
  constexpr int kCells = 100;
  const double x1 = -0.05;
  const double x2 = 0.15;  // 0.20 m sole (DESIGN.md §6)
  const double len = x2 - x1;
  const double h = len / kCells;
  double xs[kCells];
  double w[kCells];
  for (int i = 0; i < kCells; ++i) {
    xs[i] = x1 + (i + 0.5) * h;
    w[i] = (xs[i] - x1) * h;
  }
  const auto r = plantar::zmp_2d<double>(xs, w);
  PT_ASSERT_TRUE(r.ok());
  PT_EXPECT_NEAR(r.zmp_m(0), x1 + 2.0 * len / 3.0 - h * h / (6.0 * len), 1e-14);
  PT_EXPECT_NEAR(r.total_force_N, 0.5 * len * len, 1e-14);
}

PT_TEST(Zmp, ThreeDBilinearPressureMatchesIntegral) {
  // rho = (1 + x/a)(1 + y/b) on [-a, a] x [-b, b]: separable, so p_x = a/3 and p_y = b/3
  // (centroid of 1 + x/a on [-a, a]: int x (1 + x/a) / int (1 + x/a) = (2a^2/3) / (2a)).
  // The sums separate per axis; the midpoint rule is exact except for the x^2 term.
  constexpr int kNx = 20;
  constexpr int kNy = 10;
  const double a = 0.1;
  const double b = 0.05;
  const double hx = 2 * a / kNx;
  const double hy = 2 * b / kNy;
  V2 pts[kNx * kNy];
  double w[kNx * kNy];
  for (int i = 0; i < kNx; ++i) {
    for (int j = 0; j < kNy; ++j) {
      const double x = -a + (i + 0.5) * hx;
      const double y = -b + (j + 0.5) * hy;
      pts[i * kNy + j] = V2(x, y);
      w[i * kNy + j] = (1 + x / a) * (1 + y / b) * hx * hy;
    }
  }
  // Midpoint sums per axis: sum (1 + x/a) hx = 2a (exact); sum x hx = 0 (symmetric) and
  // sum x^2 hx = 2a^3/3 - 2a hx^2/12 (error term -(b - a) h^2 f''/24 with f'' = 2), so
  // sum x (1 + x/a) hx = 2a^2/3 - hx^2/6 and p_x = a/3 - hx^2/(12 a).
  const double px = a / 3 - hx * hx / (12 * a);
  const double py = b / 3 - hy * hy / (12 * b);
  const auto r = plantar::zmp_3d<double>(pts, w);
  PT_ASSERT_TRUE(r.ok());
  PT_EXPECT_NEAR(r.zmp_m.x(), px, 1e-14);
  PT_EXPECT_NEAR(r.zmp_m.y(), py, 1e-14);
  PT_EXPECT_NEAR(px, a / 3, 1e-4);  // and close to the continuous centroid
}

PT_TEST(Zmp, PointForcesHaveZeroHorizontalMomentAboutZmp) {
  // Contact points of a deformed sole at different heights with tangential forces: the ZMP is
  // where the horizontal moment of all forces vanishes (definition), checked by a cross product.
  Rng rng{99};
  V3 pts[8];
  V3 forces[8];
  for (int i = 0; i < 8; ++i) {
    pts[i] = V3(rng.uniform(-0.1, 0.1), rng.uniform(-0.05, 0.05), rng.uniform(0.0, 0.01));
    forces[i] = V3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(5, 20));
  }
  const double ground = 0.002;
  const auto r = plantar::zmp_from_point_forces<double>(pts, forces, ground);
  PT_ASSERT_TRUE(r.ok());
  const V3 zmp(r.zmp_m.x(), r.zmp_m.y(), ground);
  V3 moment = V3::Zero();
  double fz = 0.0;
  for (int i = 0; i < 8; ++i) {
    moment += (pts[i] - zmp).cross(forces[i]);
    fz += forces[i].z();
  }
  PT_EXPECT_NEAR(moment.x(), 0.0, 1e-13);
  PT_EXPECT_NEAR(moment.y(), 0.0, 1e-13);
  PT_EXPECT_NEAR(r.total_force_N, fz, 1e-12);
}

PT_TEST(Zmp, FlatPointForcesEqualPressureZmp) {
  // Four corner load cells (hand computation): (0.1 * 30 - 0.1 * 10 ...) / 60.
  const V3 pts[4] = {V3(0.1, 0.05, 0), V3(0.1, -0.05, 0), V3(-0.1, 0.05, 0), V3(-0.1, -0.05, 0)};
  const V3 f[4] = {V3(0, 0, 20), V3(0, 0, 10), V3(0, 0, 20), V3(0, 0, 10)};
  const auto r = plantar::zmp_from_point_forces<double>(pts, f);
  PT_ASSERT_TRUE(r.ok());
  PT_EXPECT_NEAR(r.zmp_m.x(), 0.0, 1e-15);
  PT_EXPECT_NEAR(r.zmp_m.y(), (0.05 * 40 - 0.05 * 20) / 60.0, 1e-15);
}

PT_TEST(Zmp, BadPressureInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double xs[3] = {0.0, 0.1, 0.2};
  const double neg[3] = {1.0, -0.5, 1.0};
  const double bad[3] = {1.0, nan, 1.0};
  const double zero[3] = {0.0, 0.0, 0.0};
  const double two[2] = {1.0, 1.0};
  PT_EXPECT_TRUE(plantar::zmp_2d<double>(xs, neg).status == plantar::ZmpStatus::kNegativePressure);
  PT_EXPECT_TRUE(plantar::zmp_2d<double>(xs, bad).status == plantar::ZmpStatus::kNonFinite);
  PT_EXPECT_TRUE(plantar::zmp_2d<double>(xs, zero).status == plantar::ZmpStatus::kNoContact);
  PT_EXPECT_TRUE(plantar::zmp_2d<double>(xs, two).status == plantar::ZmpStatus::kSizeMismatch);
  // Below the contact threshold (e.g. 2 N, seed 002's detection level) counts as no contact.
  const double light[3] = {0.5, 0.5, 0.5};
  const auto r = plantar::zmp_2d<double>(xs, light, 2.0);
  PT_EXPECT_FALSE(r.ok());
  PT_EXPECT_TRUE(r.zmp_m.allFinite());
  const V3 p[1] = {V3(0, 0, 0)};
  const V3 pull[1] = {V3(0, 0, -1)};
  PT_EXPECT_TRUE(plantar::zmp_from_point_forces<double>(p, pull).status ==
                 plantar::ZmpStatus::kNegativePressure);
}

PT_TEST(Hull, SquareWithInteriorAndEdgePoints) {
  const V2 pts[] = {V2(0.5, 0.5), V2(1, 0),   V2(0, 0),     V2(0.5, 0), V2(1, 1),
                    V2(0, 1),     V2(0, 0.3), V2(0.2, 0.7), V2(1, 1)};
  Poly hull;
  PT_EXPECT_TRUE(hull_of(pts, hull) == plantar::HullStatus::kOk);
  PT_EXPECT_EQ(hull.count, 4);
  PT_EXPECT_NEAR(shoelace_area(hull), 1.0, 1e-15);  // positive: counter-clockwise
}

PT_TEST(Hull, DoubleSupportPolygon) {
  // Two 0.2 x 0.1 m feet, centres at y = +-0.1 m, left foot 0.075 m ahead (half a step):
  // the hull is a hexagon; its area by hand = both feet + the gap region between them:
  // union box minus two corner triangles. Feet span x in [-0.1, 0.1] (right) and
  // [-0.025, 0.175] (left), y in [-0.15, -0.05] and [0.05, 0.15].
  const V2 pts[] = {V2(-0.1, -0.15),  V2(0.1, -0.15),  V2(0.1, -0.05),  V2(-0.1, -0.05),
                    V2(-0.025, 0.05), V2(0.175, 0.05), V2(0.175, 0.15), V2(-0.025, 0.15)};
  Poly hull;
  PT_ASSERT_TRUE(hull_of(pts, hull) == plantar::HullStatus::kOk);
  PT_EXPECT_EQ(hull.count, 6);
  // Bounding box 0.275 x 0.3 minus the two cut corners, right triangles with legs 0.075 (the
  // feet's x offset) and 0.2 (from the far edge of one foot to the near edge of the other).
  PT_EXPECT_NEAR(shoelace_area(hull), 0.275 * 0.3 - 2 * 0.5 * 0.075 * 0.2, 1e-15);
  // The COM halfway between the feet is inside, with margin to the nearest hull edge.
  const auto m = plantar::stability_margin(hull, V2(0.0375, 0.0));
  PT_ASSERT_TRUE(m.valid);
  PT_EXPECT_GT(m.margin_m, 0.0);
}

PT_TEST(Hull, DegenerateInputs) {
  Poly hull;
  const V2 same[] = {V2(1, 2), V2(1, 2), V2(1, 2)};
  PT_EXPECT_TRUE(hull_of(same, hull) == plantar::HullStatus::kDegenerate);
  PT_EXPECT_EQ(hull.count, 1);
  const V2 line[] = {V2(0, 0), V2(2, 2), V2(1, 1), V2(3, 3)};
  PT_EXPECT_TRUE(hull_of(line, hull) == plantar::HullStatus::kDegenerate);
  PT_EXPECT_EQ(hull.count, 2);
  // On a segment the margin is minus the distance (no interior to be inside of).
  const auto m = plantar::stability_margin(hull, V2(0, 1));
  PT_EXPECT_NEAR(m.margin_m, -std::sqrt(0.5), 1e-15);
  plantar::ConvexPolygon<double, 4> small;
  const V2 five[] = {V2(0, 0), V2(1, 0), V2(1, 1), V2(0, 1), V2(0.5, 0.5)};
  const auto too_many = plantar::convex_hull<double, 4>(five, small);
  PT_EXPECT_TRUE(too_many == plantar::HullStatus::kTooManyPoints);
  const V2 with_nan[] = {V2(0, 0), V2(std::numeric_limits<double>::quiet_NaN(), 0), V2(1, 1)};
  PT_EXPECT_TRUE(hull_of(with_nan, hull) == plantar::HullStatus::kNonFinite);
  PT_EXPECT_EQ(hull.count, 0);
  PT_EXPECT_FALSE(plantar::stability_margin(hull, V2(0, 0)).valid);
}

PT_TEST(Margin, UnitSquareHandValues) {
  const V2 pts[] = {V2(0, 0), V2(1, 0), V2(1, 1), V2(0, 1)};
  Poly sq;
  PT_ASSERT_TRUE(hull_of(pts, sq) == plantar::HullStatus::kOk);
  PT_EXPECT_NEAR(plantar::stability_margin(sq, V2(0.5, 0.5)).margin_m, 0.5, 1e-15);
  PT_EXPECT_NEAR(plantar::stability_margin(sq, V2(0.2, 0.6)).margin_m, 0.2, 1e-15);
  PT_EXPECT_NEAR(plantar::stability_margin(sq, V2(1.5, 0.5)).margin_m, -0.5, 1e-15);
  PT_EXPECT_NEAR(plantar::stability_margin(sq, V2(2, 2)).margin_m, -std::sqrt(2.0), 1e-15);
  PT_EXPECT_NEAR(plantar::stability_margin(sq, V2(1, 0.3)).margin_m, 0.0, 1e-15);
  PT_EXPECT_FALSE(
      plantar::stability_margin(sq, V2(std::numeric_limits<double>::quiet_NaN(), 0)).valid);
}

PT_TEST(Margin, RandomPointsAgainstHalfPlanesAndSampledBoundary) {
  // Inside: the margin is the smallest distance to the edge lines (half-plane form). Outside:
  // minus the distance to a densely sampled boundary (accurate to the sampling step).
  const V2 pts[] = {V2(-0.1, -0.15), V2(0.1, -0.15),   V2(0.175, 0.05),
                    V2(0.175, 0.15), V2(-0.025, 0.15), V2(-0.1, -0.05)};
  Poly poly;
  PT_ASSERT_TRUE(hull_of(pts, poly) == plantar::HullStatus::kOk);
  Rng rng{2024};
  const int n = plantar::test::kOnMcu ? 50 : 500;
  const int samples_per_edge = 400;
  for (int t = 0; t < n; ++t) {
    const V2 p(rng.uniform(-0.3, 0.35), rng.uniform(-0.3, 0.3));
    double min_line = 1e9;
    bool inside = true;
    double min_sampled = 1e9;
    for (int i = 0; i < poly.count; ++i) {
      const V2 a = poly.vertices[static_cast<std::size_t>(i)];
      const V2 b = poly.vertices[static_cast<std::size_t>((i + 1) % poly.count)];
      const V2 e = (b - a).normalized();
      const double signed_dist = e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x());
      inside = inside && signed_dist >= 0.0;
      min_line = std::fmin(min_line, signed_dist);
      for (int k = 0; k <= samples_per_edge; ++k) {
        const V2 q = a + (b - a) * (static_cast<double>(k) / samples_per_edge);
        min_sampled = std::fmin(min_sampled, (p - q).norm());
      }
    }
    const auto m = plantar::stability_margin(poly, p);
    PT_ASSERT_TRUE(m.valid);
    if (inside) {
      PT_EXPECT_NEAR(m.margin_m, min_line, 1e-14);
    } else {
      PT_EXPECT_NEAR(m.margin_m, -min_sampled, 0.3 / samples_per_edge);
      // The sampled distance is an upper bound of the true distance.
      PT_EXPECT_GE(m.margin_m, -min_sampled - 1e-15);
    }
  }
}
