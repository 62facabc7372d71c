// Kelvin-Voigt ZOH discretisation against the hand-derived analytic solution of
// z_ddot = -k z - c z_dot + u (k = alpha/m, c = beta/m) for constant u, in every damping regime.
#include <cmath>
#include <limits>

#include "plantar/common/kelvin_voigt.hpp"
#include "plantar_test.hpp"

namespace {

using plantar::KelvinVoigtParams;
using plantar::KvState;

struct Exact {
  double z;
  double v;
};

// Closed-form response from (z0, v0) under constant u after t seconds (derived by hand; see the
// case comments). Independent of the header: no matrix exponential, explicit regimes.
Exact analytic(double alpha, double beta, double m, double z0, double v0, double u, double t) {
  const double k = alpha / m;
  const double c = beta / m;
  if (k == 0.0 && c == 0.0) {  // ballistic: z = z0 + v0 t + u t^2 / 2
    return {z0 + v0 * t + 0.5 * u * t * t, v0 + u * t};
  }
  if (k == 0.0) {  // pure damper: v = u/c + (v0 - u/c) e^{-ct}
    const double vinf = u / c;
    const double e = std::exp(-c * t);
    return {z0 + vinf * t + (v0 - vinf) * (1.0 - e) / c, vinf + (v0 - vinf) * e};
  }
  // Spring present: x = z - u/k obeys the homogeneous equation.
  const double zs = u / k;
  const double x0 = z0 - zs;
  const double disc = c * c - 4.0 * k;
  if (disc < 0.0) {  // underdamped: x = e^{st}(x0 cos wt + (v0 - s x0)/w sin wt), s = -c/2
    const double s = -0.5 * c;
    const double w = 0.5 * std::sqrt(-disc);
    const double e = std::exp(s * t);
    const double cw = std::cos(w * t);
    const double sw = std::sin(w * t);
    return {zs + e * (x0 * cw + (v0 - s * x0) / w * sw),
            e * (v0 * cw + (s * v0 - k * x0) / w * sw)};
  }
  if (disc > 0.0) {  // overdamped: x = c1 e^{r1 t} + c2 e^{r2 t}
    const double r1 = 0.5 * (-c + std::sqrt(disc));
    const double r2 = 0.5 * (-c - std::sqrt(disc));
    const double c1 = (v0 - r2 * x0) / (r1 - r2);
    const double c2 = x0 - c1;
    return {zs + c1 * std::exp(r1 * t) + c2 * std::exp(r2 * t),
            r1 * c1 * std::exp(r1 * t) + r2 * c2 * std::exp(r2 * t)};
  }
  const double r = -0.5 * c;  // critical: x = (x0 + (v0 - r x0) t) e^{rt}
  const double e = std::exp(r * t);
  return {zs + (x0 + (v0 - r * x0) * t) * e, e * (v0 + r * (v0 - r * x0) * t)};
}

struct Case {
  const char* name;
  double alpha;
  double beta;
  double m;
};

// Soft dice-like material (seed 002: 0.1 kg dice, 25 ms MPC step), effective mass 0.8 kg.
constexpr double kMass = 0.8;
const Case kCases[] = {
    {"underdamped", 2000.0, 12.0, kMass},
    {"overdamped", 2000.0, 400.0, kMass},
    {"critical", 2000.0, 2.0 * std::sqrt(2000.0 / kMass) * kMass, kMass},
    {"pure_damper", 0.0, 30.0, kMass},
    {"free_flight", 0.0, 0.0, kMass},
};

template <typename T>
void check_against_analytic(const Case& cs, double dt, int steps, double tol_rel) {
  const KelvinVoigtParams<T> p{static_cast<T>(cs.alpha), static_cast<T>(cs.beta),
                               static_cast<T>(cs.m)};
  const auto d = plantar::discretize_kelvin_voigt(p, static_cast<T>(dt));
  PT_ASSERT_TRUE(d.valid);
  const double z0 = 0.002;
  const double v0 = 0.9;  // pre-impact speed of the paper's experiment, m/s
  const double u = -3.0;  // commanded contact-space deceleration, m/s^2
  KvState<T> s(static_cast<T>(z0), static_cast<T>(v0));
  for (int i = 0; i < steps; ++i) {
    s = d.step(s, static_cast<T>(u));
  }
  const Exact ex = analytic(cs.alpha, cs.beta, cs.m, z0, v0, u, dt * steps);
  const double scale_z = std::fabs(ex.z) + 1e-3;
  const double scale_v = std::fabs(ex.v) + 1e-2;
  PT_EXPECT_NEAR(static_cast<double>(s(0)), ex.z, tol_rel * scale_z);
  PT_EXPECT_NEAR(static_cast<double>(s(1)), ex.v, tol_rel * scale_v);
}

}  // namespace

PT_TEST(KelvinVoigt, ZohMatchesAnalyticDouble) {
  for (const Case& cs : kCases) {
    check_against_analytic<double>(cs, 0.025, 40, 1e-10);  // one second of 25 ms steps
    check_against_analytic<double>(cs, 0.001, 200, 1e-10);
  }
}

PT_TEST(KelvinVoigt, ZohMatchesAnalyticFloat) {
  for (const Case& cs : kCases) {
    check_against_analytic<float>(cs, 0.025, 20, 2e-4);
  }
}

PT_TEST(KelvinVoigt, OneStepMatricesAreColumnResponses) {
  // Column j of A_d is the response to the unit initial state e_j with u = 0; B_d is the
  // response from rest to u = 1 (definition of the ZOH).
  const Case& cs = kCases[0];
  const double dt = 0.025;
  const KelvinVoigtParams<double> p{cs.alpha, cs.beta, cs.m};
  const auto d = plantar::discretize_kelvin_voigt(p, dt);
  PT_ASSERT_TRUE(d.valid);
  const Exact e0 = analytic(cs.alpha, cs.beta, cs.m, 1.0, 0.0, 0.0, dt);
  const Exact e1 = analytic(cs.alpha, cs.beta, cs.m, 0.0, 1.0, 0.0, dt);
  const Exact eu = analytic(cs.alpha, cs.beta, cs.m, 0.0, 0.0, 1.0, dt);
  PT_EXPECT_NEAR(d.A_d(0, 0), e0.z, 1e-12);
  PT_EXPECT_NEAR(d.A_d(1, 0), e0.v, 1e-9);
  PT_EXPECT_NEAR(d.A_d(0, 1), e1.z, 1e-12);
  PT_EXPECT_NEAR(d.A_d(1, 1), e1.v, 1e-12);
  PT_EXPECT_NEAR(d.B_d(0), eu.z, 1e-14);
  PT_EXPECT_NEAR(d.B_d(1), eu.v, 1e-12);
}

PT_TEST(KelvinVoigt, AppendixCDGiveVelocityDifferenceOverDt) {
  // z_ddot_i = (z_dot_{i+1} - z_dot_i) / dt with z_dot_{i+1} from the analytic solution.
  for (const Case& cs : kCases) {
    const double dt = 0.025;
    const auto d =
        plantar::discretize_kelvin_voigt(KelvinVoigtParams<double>{cs.alpha, cs.beta, cs.m}, dt);
    PT_ASSERT_TRUE(d.valid);
    const double z = 0.004;
    const double v = 0.3;
    const double u = 5.0;
    const Exact next = analytic(cs.alpha, cs.beta, cs.m, z, v, u, dt);
    const double expected = (next.v - v) / dt;
    PT_EXPECT_NEAR(d.acceleration_mps2(KvState<double>(z, v), u), expected,
                   1e-9 * (std::fabs(expected) + 1.0));
  }
}

PT_TEST(KelvinVoigt, StiffMaterialStaysAccurate) {
  // alpha dt^2 / m = 1.25e4: many halvings; the ZOH stays exact where Euler would explode.
  const KelvinVoigtParams<double> p{4.0e5, 800.0, 0.8};
  const auto d = plantar::discretize_kelvin_voigt(p, 0.05);
  PT_ASSERT_TRUE(d.valid);
  const Exact ex = analytic(4.0e5, 800.0, 0.8, 0.001, 0.5, 2.0, 0.05);
  const KvState<double> s = d.step(KvState<double>(0.001, 0.5), 2.0);
  PT_EXPECT_NEAR(s(0), ex.z, 1e-12);
  PT_EXPECT_NEAR(s(1), ex.v, 1e-9);
}

PT_TEST(KelvinVoigt, ForceSignConvention) {
  const KelvinVoigtParams<float> p{2000.0F, 10.0F, 0.5F};
  // Penetrating: the material pushes back with alpha z + beta z_dot.
  PT_EXPECT_NEAR(plantar::kelvin_voigt_contact_force_N(p, KvState<float>(0.01F, 0.5F)), 25.0, 1e-4);
  // Fast retraction would pull: a unilateral contact gives zero instead.
  PT_EXPECT_EQ(plantar::kelvin_voigt_contact_force_N(p, KvState<float>(0.001F, -1.0F)), 0.0F);
  PT_EXPECT_NEAR(plantar::kelvin_voigt_linear_force_N(p, KvState<float>(0.001F, -1.0F)), -8.0,
                 1e-5);
  // Out of contact.
  PT_EXPECT_EQ(plantar::kelvin_voigt_contact_force_N(p, KvState<float>(-0.01F, 1.0F)), 0.0F);
  // The continuous model decelerates a penetrating body: z_ddot < 0 for z > 0, u = 0.
  const auto a = plantar::kelvin_voigt_continuous_A(p);
  const KvState<float> s_dot = a * KvState<float>(0.01F, 0.0F);
  PT_EXPECT_LT(s_dot(1), 0.0F);
}

PT_TEST(KelvinVoigt, BadInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PT_EXPECT_FALSE(
      plantar::discretize_kelvin_voigt(KelvinVoigtParams<double>{1.0, 1.0, 0.0}, 0.01).valid);
  PT_EXPECT_FALSE(
      plantar::discretize_kelvin_voigt(KelvinVoigtParams<double>{nan, 1.0, 1.0}, 0.01).valid);
  PT_EXPECT_FALSE(
      plantar::discretize_kelvin_voigt(KelvinVoigtParams<double>{1.0, 1.0, 1.0}, nan).valid);
  PT_EXPECT_FALSE(
      plantar::discretize_kelvin_voigt(KelvinVoigtParams<double>{1.0, 1.0, 1.0}, -0.01).valid);
  PT_EXPECT_FALSE(
      plantar::discretize_kelvin_voigt(KelvinVoigtParams<double>{1.0, 1.0, 1.0}, inf).valid);
  // Overflow of exp(A dt) (a wildly unstable "material") is reported, not returned as inf.
  const auto bad =
      plantar::discretize_kelvin_voigt(KelvinVoigtParams<float>{-1e6F, -1e4F, 1e-3F}, 10.0F);
  PT_EXPECT_FALSE(bad.valid);
  PT_EXPECT_TRUE(bad.A_d.allFinite());
}
