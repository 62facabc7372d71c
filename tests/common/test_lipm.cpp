// LIPM closed form against RK4 integration of x_ddot = (g/z_c) x, orbital energy conservation,
// and the seed 003 foot-placement formula against the energy definition.
#include <cmath>
#include <limits>

#include "plantar/common/lipm.hpp"
#include "plantar_test.hpp"

namespace {

constexpr double kComHeight = 0.9;  // m (DESIGN.md §6)
constexpr double kG = 9.80665;

struct Xv {
  double x;
  double v;
};

// Classical RK4 on (x, v)' = (v, w2 x).
Xv rk4(Xv s, double w2, double dt, int steps) {
  for (int i = 0; i < steps; ++i) {
    const Xv k1{s.v, w2 * s.x};
    const Xv k2{s.v + 0.5 * dt * k1.v, w2 * (s.x + 0.5 * dt * k1.x)};
    const Xv k3{s.v + 0.5 * dt * k2.v, w2 * (s.x + 0.5 * dt * k2.x)};
    const Xv k4{s.v + dt * k3.v, w2 * (s.x + dt * k3.x)};
    s.x += dt / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x);
    s.v += dt / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
  }
  return s;
}

}  // namespace

PT_TEST(Lipm, ClosedFormMatchesRk4) {
  const plantar::Lipm<double> lipm(kComHeight, kG);
  PT_ASSERT_TRUE(lipm.valid());
  PT_EXPECT_NEAR(lipm.time_constant_s(), std::sqrt(kComHeight / kG), 1e-15);
  const int steps = plantar::test::kOnMcu ? 1000 : 10000;
  const double horizon = 0.8;  // s: most of a step at 0.3 m/s
  const struct {
    double x0, v0;
  } starts[] = {{-0.075, 0.45}, {0.02, -0.1}, {0.0, 0.3}, {0.05, 0.0}};
  for (const auto& st : starts) {
    const Xv num = rk4({st.x0, st.v0}, kG / kComHeight, horizon / steps, steps);
    const auto cf = lipm.propagate({st.x0, st.v0}, horizon);
    PT_EXPECT_NEAR(cf.position_m, num.x, 1e-9);
    PT_EXPECT_NEAR(cf.velocity_mps, num.v, 1e-9);
  }
}

PT_TEST(Lipm, FloatClosedFormMatchesDouble) {
  const plantar::Lipm<float> lipm_f(0.9F, 9.80665F);
  const plantar::Lipm<double> lipm_d(kComHeight, kG);
  const auto f = lipm_f.propagate({-0.075F, 0.45F}, 0.5F);
  const auto d = lipm_d.propagate({-0.075, 0.45}, 0.5);
  PT_EXPECT_NEAR(f.position_m, d.position_m, 1e-6);
  PT_EXPECT_NEAR(f.velocity_mps, d.velocity_mps, 1e-5);
}

PT_TEST(Lipm, OrbitalEnergyIsConserved) {
  const plantar::Lipm<double> lipm(kComHeight, kG);
  const plantar::LipmAxisState<double> s0{-0.06, 0.35};
  const double e0 = 0.5 * 0.35 * 0.35 - kG / (2.0 * kComHeight) * 0.06 * 0.06;  // by hand
  PT_EXPECT_NEAR(lipm.orbital_energy(s0), e0, 1e-15);
  for (double t : {0.1, 0.4, 0.9, -0.3}) {
    PT_EXPECT_NEAR(lipm.orbital_energy(lipm.propagate(s0, t)), e0, 1e-13);
  }
}

PT_TEST(Lipm, FootPlacementFromEnergies) {
  // Pick the exchange point and speed, compute both energies from their definition (relative
  // to the old foot at 0 and the new foot at s), and recover the exchange point.
  const plantar::Lipm<double> lipm(kComHeight, kG);
  const double s = 0.15;  // step length, m (DESIGN.md §6)
  const double w2 = kG / kComHeight;
  for (double xf : {0.05, 0.075, 0.11}) {
    const double v = 0.3;
    const double e1 = 0.5 * v * v - 0.5 * w2 * xf * xf;
    const double e2 = 0.5 * v * v - 0.5 * w2 * (xf - s) * (xf - s);
    const auto fp = lipm.exchange_position(s, e1, e2);
    PT_ASSERT_TRUE(fp.valid);
    PT_EXPECT_NEAR(fp.exchange_position_m, xf, 1e-14);
  }
  // Periodic gait (E1 = E2): exchange exactly halfway between the feet.
  const auto sym = lipm.exchange_position(s, 0.01, 0.01);
  PT_EXPECT_NEAR(sym.exchange_position_m, 0.5 * s, 1e-15);
}

PT_TEST(Lipm, PlanarPropagationIsPerAxis) {
  const plantar::Lipm<double> lipm(kComHeight, kG);
  Eigen::Vector2d p;
  Eigen::Vector2d v;
  bool ok = false;
  lipm.propagate(Eigen::Vector2d(-0.05, 0.04), Eigen::Vector2d(0.3, -0.1), 0.4, p, v, &ok);
  PT_EXPECT_TRUE(ok);
  const auto x = lipm.propagate({-0.05, 0.3}, 0.4);
  const auto y = lipm.propagate({0.04, -0.1}, 0.4);
  PT_EXPECT_EQ(p.x(), x.position_m);
  PT_EXPECT_EQ(p.y(), y.position_m);
  PT_EXPECT_EQ(v.x(), x.velocity_mps);
  PT_EXPECT_EQ(v.y(), y.velocity_mps);
}

PT_TEST(Lipm, BadInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PT_EXPECT_FALSE(plantar::Lipm<double>(0.0).valid());
  PT_EXPECT_FALSE(plantar::Lipm<double>(-0.9).valid());
  PT_EXPECT_FALSE(plantar::Lipm<double>(nan).valid());
  const plantar::Lipm<double> lipm(kComHeight, kG);
  bool ok = true;
  const auto s = lipm.propagate({0.01, 0.2}, nan, &ok);
  PT_EXPECT_FALSE(ok);
  PT_EXPECT_EQ(s.position_m, 0.01);
  PT_EXPECT_FALSE(lipm.exchange_position(0.0, 0.01, 0.02).valid);
  PT_EXPECT_FALSE(lipm.exchange_position(0.15, nan, 0.02).valid);
}
