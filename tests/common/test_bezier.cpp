// Bezier curves: seed 003's 6th-order swing (S = 85 mm, H = 35 mm, T = 1 s), derivatives against
// the seed's explicit binomial formulas and finite differences, linear precision.
#include <cmath>
#include <cstdint>
#include <limits>

#include "plantar/common/bezier.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using Vec3d = Eigen::Vector3d;

using Rng = plantar::test::XorShift64Star;

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) {
    c = c * (n - k + i) / i;
  }
  return c;
}

double bernstein(int n, int k, double u) {
  return binomial(n, k) * std::pow(1.0 - u, n - k) * std::pow(u, k);
}

constexpr double kStep = 0.085;    // S, m
constexpr double kHeight = 0.035;  // H, m
constexpr double kDuration = 1.0;  // T_m, s

}  // namespace

PT_TEST(Bezier, SwingApexIsStepHeight) {
  plantar::SwingBezier6<double> swing;
  PT_ASSERT_TRUE(swing.configure(Vec3d::Zero(), Vec3d(kStep, 0.0, 0.0), kHeight, kDuration));
  // Apex found by dense sampling, not from the construction.
  const int n = plantar::test::kOnMcu ? 2000 : 20000;
  double peak_z = -1.0;
  double peak_t = -1.0;
  for (int i = 0; i <= n; ++i) {
    const double t = kDuration * i / n;
    const auto s = swing.sample(t);
    if (s.position_m.z() > peak_z) {
      peak_z = s.position_m.z();
      peak_t = t;
    }
  }
  PT_EXPECT_NEAR(peak_z, kHeight, 1e-4);  // issue 3: 35 mm +- 0.1 mm
  PT_EXPECT_NEAR(peak_t, 0.5 * kDuration, 1e-3);
  // Ends at the step length, starts at the origin, lateral coordinate untouched.
  const Vec3d end = swing.sample(kDuration).position_m;
  const Vec3d mid = swing.sample(0.37).position_m;
  PT_EXPECT_NEAR(end.x(), kStep, 1e-15);
  PT_EXPECT_NEAR(swing.sample(0.0).position_m.norm(), 0.0, 1e-15);
  PT_EXPECT_NEAR(mid.y(), 0.0, 1e-15);
  // Forward progress is monotonic (no backward foot motion).
  double last_x = -1.0;
  bool monotonic = true;
  for (int i = 0; i <= 200; ++i) {
    const double x = swing.sample(kDuration * i / 200).position_m.x();
    monotonic = monotonic && x >= last_x;
    last_x = x;
  }
  PT_EXPECT_TRUE(monotonic);
}

PT_TEST(Bezier, SwingHasZeroVelocityAndAccelerationAtBothEnds) {
  plantar::SwingBezier6<double> swing;
  PT_ASSERT_TRUE(
      swing.configure(Vec3d(0.1, 0.05, 0.0), Vec3d(0.1 + kStep, 0.05, 0.0), kHeight, kDuration));
  for (double t : {0.0, kDuration}) {
    const auto s = swing.sample(t);
    PT_EXPECT_TRUE(s.valid);
    PT_EXPECT_NEAR(s.velocity_mps.norm(), 0.0, 1e-14);
    PT_EXPECT_NEAR(s.acceleration_mps2.norm(), 0.0, 1e-13);
  }
  // Independently by finite differences of the position: displacement within h of an end is
  // O(h^3) when velocity and acceleration vanish there (|p(h) - p(0)| <= c h^3).
  const double h = 1e-3;
  const Vec3d p0 = swing.sample(0.0).position_m;
  const Vec3d p1 = swing.sample(kDuration).position_m;
  PT_EXPECT_LT((swing.sample(h).position_m - p0).norm(), 10.0 * h * h * h);
  PT_EXPECT_LT((swing.sample(kDuration - h).position_m - p1).norm(), 10.0 * h * h * h);
}

PT_TEST(Bezier, FloatSwingApex) {
  plantar::SwingBezier6<float> swing;
  PT_ASSERT_TRUE(
      swing.configure(Eigen::Vector3f::Zero(), Eigen::Vector3f(0.085F, 0.0F, 0.0F), 0.035F, 1.0F));
  float peak = -1.0F;
  for (int i = 0; i <= 1000; ++i) {
    const float z = swing.sample(static_cast<float>(i) / 1000.0F).position_m.z();
    peak = z > peak ? z : peak;
  }
  PT_EXPECT_NEAR(peak, 0.035, 1e-4);
  PT_EXPECT_NEAR(swing.sample(0.0F).velocity_mps.norm(), 0.0, 1e-6);
  PT_EXPECT_NEAR(swing.sample(1.0F).acceleration_mps2.norm(), 0.0, 1e-5);
}

PT_TEST(Bezier, DerivativesMatchSeedFormulas) {
  // Seed 003 §3.2: v = 6 sum_{k<=5} C(5,k)(1-u)^(5-k)u^k (P_{k+1}-P_k),
  //                a = 30 sum_{k<=4} C(4,k)(1-u)^(4-k)u^k (P_{k+2}-2P_{k+1}+P_k).
  Rng rng{42};
  Eigen::Matrix<double, 3, 7> cp;
  for (int k = 0; k < 7; ++k) {
    cp.col(k) = Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  const plantar::BezierCurve<double, 6, 3> curve(cp);
  for (double u : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    Vec3d b = Vec3d::Zero();
    Vec3d v = Vec3d::Zero();
    Vec3d a = Vec3d::Zero();
    for (int k = 0; k <= 6; ++k) {
      b += bernstein(6, k, u) * cp.col(k);
    }
    for (int k = 0; k <= 5; ++k) {
      v += 6.0 * bernstein(5, k, u) * (cp.col(k + 1) - cp.col(k));
    }
    for (int k = 0; k <= 4; ++k) {
      a += 30.0 * bernstein(4, k, u) * (cp.col(k + 2) - 2.0 * cp.col(k + 1) + cp.col(k));
    }
    PT_EXPECT_NEAR((curve.position(u) - b).norm(), 0.0, 1e-14);
    PT_EXPECT_NEAR((curve.derivative(u, 1) - v).norm(), 0.0, 1e-13);
    PT_EXPECT_NEAR((curve.derivative(u, 2) - a).norm(), 0.0, 1e-12);
  }
  PT_EXPECT_NEAR(curve.derivative(0.3, 7).norm(), 0.0, 0.0);  // beyond the order
}

PT_TEST(Bezier, DerivativeMatchesFiniteDifferences) {
  Rng rng{7};
  Eigen::Matrix<double, 2, 6> cp;
  for (int k = 0; k < 6; ++k) {
    cp.col(k) = Eigen::Vector2d(rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  const plantar::BezierCurve<double, 5, 2> curve(cp);
  const double h = 1e-5;
  for (double u : {0.2, 0.45, 0.9}) {
    for (int r = 1; r <= 3; ++r) {
      const Eigen::Vector2d fd =
          (curve.derivative(u + h, r - 1) - curve.derivative(u - h, r - 1)) / (2.0 * h);
      PT_EXPECT_NEAR((curve.derivative(u, r) - fd).norm(), 0.0, 1e-6 * (1.0 + fd.norm()));
    }
  }
}

PT_TEST(Bezier, LinearPrecision) {
  // Equally spaced collinear control points P_k = k/n give B(u) = u for any order.
  Eigen::Matrix<double, 1, 8> cp;
  for (int k = 0; k < 8; ++k) {
    cp(0, k) = k / 7.0;
  }
  const plantar::BezierCurve<double, 7, 1> curve(cp);
  for (double u : {0.0, 0.1, 0.33, 0.8, 1.0}) {
    const double p = curve.position(u)(0);
    const double v = curve.derivative(u, 1)(0);
    const double acc = curve.derivative(u, 2)(0);
    PT_EXPECT_NEAR(p, u, 1e-15);
    PT_EXPECT_NEAR(v, 1.0, 1e-13);
    PT_EXPECT_NEAR(acc, 0.0, 1e-11);
  }
}

PT_TEST(Bezier, BadInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  plantar::SwingBezier6<double> swing;
  PT_EXPECT_FALSE(swing.sample(0.5).valid);  // not configured
  PT_EXPECT_FALSE(swing.configure(Vec3d::Zero(), Vec3d(kStep, 0, 0), kHeight, 0.0));
  PT_EXPECT_FALSE(swing.configure(Vec3d::Zero(), Vec3d(kStep, 0, 0), kHeight, -1.0));
  PT_EXPECT_FALSE(swing.configure(Vec3d::Zero(), Vec3d(nan, 0, 0), kHeight, 1.0));
  PT_EXPECT_FALSE(swing.configure(Vec3d::Zero(), Vec3d(kStep, 0, 0), nan, 1.0));
  PT_EXPECT_FALSE(swing.valid());
  PT_ASSERT_TRUE(swing.configure(Vec3d::Zero(), Vec3d(kStep, 0, 0), kHeight, kDuration));
  const auto s = swing.sample(nan);
  PT_EXPECT_FALSE(s.valid);
  PT_EXPECT_TRUE(s.position_m.allFinite());
  // Out-of-range times clamp to the ends.
  const Vec3d late = swing.sample(5.0).position_m;
  const Vec3d early = swing.sample(-1.0).position_m;
  PT_EXPECT_NEAR(late.x(), kStep, 1e-15);
  PT_EXPECT_NEAR(early.x(), 0.0, 1e-15);
}
