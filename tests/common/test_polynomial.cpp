// Quintic interpolation (seed 000 swing ankle): boundary conditions, a 6x6 linear solve as the
// second method, and the minimum-jerk closed form for rest-to-rest motion.
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "plantar/common/polynomial.hpp"
#include "plantar_test.hpp"

namespace {

using State3 = plantar::BoundaryState<double, 3>;
using Vec3d = Eigen::Vector3d;

// Take-off and landing states of an ankle (m, m/s, m/s^2), not at rest.
const State3 kStart{Vec3d(0.0, 0.1, 0.08), Vec3d(0.3, 0.0, 0.2), Vec3d(1.0, -0.5, 2.0)};
const State3 kEnd{Vec3d(0.3, 0.1, 0.08), Vec3d(0.2, 0.05, -0.3), Vec3d(-2.0, 0.0, -1.0)};
constexpr double kDuration = 0.8;

}  // namespace

PT_TEST(Quintic, HitsAllSixBoundaryConditions) {
  plantar::QuinticSegment<double, 3> seg;
  PT_ASSERT_TRUE(seg.configure(kStart, kEnd, kDuration));
  const auto s0 = seg.sample(0.0);
  const auto s1 = seg.sample(kDuration);
  PT_EXPECT_NEAR((s0.position_m - kStart.position_m).norm(), 0.0, 1e-15);
  PT_EXPECT_NEAR((s0.velocity_mps - kStart.velocity_mps).norm(), 0.0, 1e-14);
  PT_EXPECT_NEAR((s0.acceleration_mps2 - kStart.acceleration_mps2).norm(), 0.0, 1e-13);
  PT_EXPECT_NEAR((s1.position_m - kEnd.position_m).norm(), 0.0, 1e-14);
  PT_EXPECT_NEAR((s1.velocity_mps - kEnd.velocity_mps).norm(), 0.0, 1e-13);
  PT_EXPECT_NEAR((s1.acceleration_mps2 - kEnd.acceleration_mps2).norm(), 0.0, 1e-12);
}

PT_TEST(Quintic, MatchesLinearSolveOfBoundaryConditions) {
  // Second method: coefficients of p(t) = sum a_k t^k from the 6x6 system in physical time.
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  const double t = kDuration;
  for (int k = 0; k < 6; ++k) {
    m(0, k) = (k == 0) ? 1.0 : 0.0;
    m(1, k) = (k == 1) ? 1.0 : 0.0;
    m(2, k) = (k == 2) ? 2.0 : 0.0;
    m(3, k) = std::pow(t, k);
    m(4, k) = k >= 1 ? k * std::pow(t, k - 1) : 0.0;
    m(5, k) = k >= 2 ? k * (k - 1) * std::pow(t, k - 2) : 0.0;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(m);
  plantar::QuinticSegment<double, 3> seg;
  PT_ASSERT_TRUE(seg.configure(kStart, kEnd, kDuration));
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Matrix<double, 6, 1> rhs;
    rhs << kStart.position_m(axis), kStart.velocity_mps(axis), kStart.acceleration_mps2(axis),
        kEnd.position_m(axis), kEnd.velocity_mps(axis), kEnd.acceleration_mps2(axis);
    const Eigen::Matrix<double, 6, 1> a = lu.solve(rhs);
    for (double tau : {0.1, 0.25, 0.5, 0.61}) {
      double p = 0.0;
      double v = 0.0;
      double acc = 0.0;
      for (int k = 0; k < 6; ++k) {
        p += a(k) * std::pow(tau, k);
        v += k >= 1 ? k * a(k) * std::pow(tau, k - 1) : 0.0;
        acc += k >= 2 ? k * (k - 1) * a(k) * std::pow(tau, k - 2) : 0.0;
      }
      const auto s = seg.sample(tau);
      PT_EXPECT_NEAR(s.position_m(axis), p, 1e-13);
      PT_EXPECT_NEAR(s.velocity_mps(axis), v, 1e-12);
      PT_EXPECT_NEAR(s.acceleration_mps2(axis), acc, 1e-11);
    }
  }
}

PT_TEST(Quintic, RestToRestIsMinimumJerk) {
  // p = p0 + D (10 u^3 - 15 u^4 + 6 u^5), u = t / T.
  const plantar::BoundaryState<float, 1> start{Eigen::Matrix<float, 1, 1>(0.2F),
                                               Eigen::Matrix<float, 1, 1>(0.0F),
                                               Eigen::Matrix<float, 1, 1>(0.0F)};
  const plantar::BoundaryState<float, 1> end{Eigen::Matrix<float, 1, 1>(0.5F),
                                             Eigen::Matrix<float, 1, 1>(0.0F),
                                             Eigen::Matrix<float, 1, 1>(0.0F)};
  plantar::QuinticSegment<float, 1> seg;
  PT_ASSERT_TRUE(seg.configure(start, end, 2.0F));
  for (int i = 0; i <= 10; ++i) {
    const double u = i / 10.0;
    const double expected = 0.2 + 0.3 * (10 * u * u * u - 15 * u * u * u * u + 6 * std::pow(u, 5));
    const double expected_v = 0.3 * (30 * u * u - 60 * u * u * u + 30 * u * u * u * u) / 2.0;
    const auto s = seg.sample(static_cast<float>(2.0 * u));
    PT_EXPECT_NEAR(s.position_m(0), expected, 1e-6);
    PT_EXPECT_NEAR(s.velocity_mps(0), expected_v, 1e-6);
  }
}

PT_TEST(Quintic, BadInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  plantar::QuinticSegment<double, 3> seg;
  PT_EXPECT_FALSE(seg.sample(0.1).valid);
  PT_EXPECT_FALSE(seg.configure(kStart, kEnd, 0.0));
  PT_EXPECT_FALSE(seg.configure(kStart, kEnd, nan));
  State3 bad = kEnd;
  bad.velocity_mps.x() = nan;
  PT_EXPECT_FALSE(seg.configure(kStart, bad, kDuration));
  PT_EXPECT_FALSE(seg.valid());
  PT_ASSERT_TRUE(seg.configure(kStart, kEnd, kDuration));
  PT_EXPECT_FALSE(seg.sample(nan).valid);
  PT_EXPECT_TRUE(seg.sample(nan).position_m.allFinite());
  // Clamped outside [0, T].
  PT_EXPECT_NEAR((seg.sample(2.0).position_m - kEnd.position_m).norm(), 0.0, 1e-14);
}
