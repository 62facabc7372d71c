// RLS (seed 002 eq. 19-21) against batch least squares (eq. 17) solved independently by
// Cramer's rule on sums accumulated here, and against the ground-truth material.
#include <cmath>
#include <cstdint>
#include <limits>

#include "plantar/common/rls.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using Vec2 = Eigen::Matrix<double, 2, 1>;

// xorshift64*: deterministic, no std::random on the MCU.
using Rng = plantar::test::XorShift64Star;

constexpr double kAlpha = 2000.0;  // N/m
constexpr double kBeta = 15.0;     // N s/m
constexpr double kPi = 3.14159265358979323846;
constexpr int kSamples = plantar::test::kOnMcu ? 120 : 1000;

// Sinusoidal exploratory penetration (seed 002 §VI): z = 5 mm (1 - cos 2 pi 2 t) + 1 mm, 1 kHz.
Vec2 penetration_state(int i) {
  const double t = 0.001 * i;
  const double w = 2.0 * kPi * 2.0;
  return Vec2(0.005 * (1.0 - std::cos(w * t)) + 0.001, 0.005 * w * std::sin(w * t));
}

// Weighted (ridge) batch least squares by Cramer's rule on the 2x2 normal equations.
struct Batch {
  double sxx = 0, sxy = 0, syy = 0, fx = 0, fy = 0;
  void add(const Vec2& s, double f, double weight) {
    sxx += weight * s(0) * s(0);
    sxy += weight * s(0) * s(1);
    syy += weight * s(1) * s(1);
    fx += weight * f * s(0);
    fy += weight * f * s(1);
  }
  Vec2 solve(double lambda) const {
    const double a = sxx + lambda;
    const double d = syy + lambda;
    const double det = a * d - sxy * sxy;
    return Vec2((fx * d - fy * sxy) / det, (a * fy - sxy * fx) / det);
  }
};

}  // namespace

PT_TEST(Rls, RecoversMaterialExactlyFromNoiseFreeData) {
  plantar::KelvinVoigtRls<double> rls;
  for (int i = 0; i < kSamples; ++i) {
    const Vec2 s = penetration_state(i);
    rls.add_sample(s, kAlpha * s(0) + kBeta * s(1));
  }
  PT_ASSERT_TRUE(rls.has_estimate());
  PT_EXPECT_TRUE(rls.status() == plantar::RlsStatus::kOk);
  PT_EXPECT_NEAR(rls.estimate()(0), kAlpha, 1e-9 * kAlpha);
  PT_EXPECT_NEAR(rls.estimate()(1), kBeta, 1e-9 * kBeta);
}

PT_TEST(Rls, FloatRecoversMaterialFromNoiseFreeData) {
  plantar::KelvinVoigtRls<float> rls;
  for (int i = 0; i < kSamples; ++i) {
    const Vec2 s = penetration_state(i);
    const Eigen::Matrix<float, 2, 1> sf = s.cast<float>();
    rls.add_sample(sf, static_cast<float>(kAlpha) * sf(0) + static_cast<float>(kBeta) * sf(1));
  }
  PT_ASSERT_TRUE(rls.has_estimate());
  PT_EXPECT_NEAR(rls.estimate()(0), kAlpha, 1e-3 * kAlpha);
  PT_EXPECT_NEAR(rls.estimate()(1), kBeta, 1e-3 * kBeta);
}

PT_TEST(Rls, EqualsBatchLeastSquaresOnNoisyData) {
  plantar::KelvinVoigtRls<double> rls;
  Batch batch;
  Rng rng{0x9E3779B97F4A7C15ULL};
  for (int i = 0; i < kSamples; ++i) {
    // Noise on the measured state (encoder, FK) and on the force sensor (+-0.5 N).
    const Vec2 truth = penetration_state(i);
    const Vec2 s = truth + Vec2(rng.uniform(-2e-5, 2e-5), rng.uniform(-2e-3, 2e-3));
    const double f = kAlpha * truth(0) + kBeta * truth(1) + rng.uniform(-0.5, 0.5);
    rls.add_sample(s, f);
    batch.add(s, f, 1.0);
  }
  const Vec2 expected = batch.solve(0.0);
  PT_ASSERT_TRUE(rls.has_estimate());
  PT_EXPECT_NEAR(rls.estimate()(0), expected(0), 1e-9 * kAlpha);
  PT_EXPECT_NEAR(rls.estimate()(1), expected(1), 1e-9 * kBeta);
  // Noise moves the estimate but it stays close to the material.
  PT_EXPECT_NEAR(rls.estimate()(0), kAlpha, 0.05 * kAlpha);
  PT_EXPECT_NEAR(rls.estimate()(1), kBeta, 0.2 * kBeta);
}

PT_TEST(Rls, ResidualIsOrthogonalToRegressors) {
  // Optimality of least squares without any solver: S (F - theta S)^T = 0.
  plantar::KelvinVoigtRls<double> rls;
  Rng rng{12345};
  Vec2 states[kSamples];
  double forces[kSamples];
  for (int i = 0; i < kSamples; ++i) {
    states[i] = penetration_state(i);
    forces[i] = kAlpha * states[i](0) + kBeta * states[i](1) + rng.uniform(-1.0, 1.0);
    rls.add_sample(states[i], forces[i]);
  }
  Vec2 correlation = Vec2::Zero();
  Vec2 scale = Vec2::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const double r = forces[i] - rls.predict(states[i]);
    correlation += r * states[i];
    scale += (std::fabs(forces[i]) * states[i]).cwiseAbs();
  }
  PT_EXPECT_NEAR(correlation(0), 0.0, 1e-11 * scale(0));
  PT_EXPECT_NEAR(correlation(1), 0.0, 1e-11 * scale(1));
}

PT_TEST(Rls, RegularisationEqualsRidgeRegression) {
  const double lambda = 1e-3;
  plantar::RlsConfig<double> cfg;
  cfg.regularization = lambda;
  plantar::KelvinVoigtRls<double> rls(cfg);
  Batch batch;
  Rng rng{777};
  for (int i = 0; i < kSamples; ++i) {
    const Vec2 s = penetration_state(i);
    const double f = kAlpha * s(0) + kBeta * s(1) + rng.uniform(-0.5, 0.5);
    rls.add_sample(s, f);
    batch.add(s, f, 1.0);
  }
  const Vec2 expected = batch.solve(lambda);
  PT_EXPECT_NEAR(rls.estimate()(0), expected(0), 1e-9 * kAlpha);
  PT_EXPECT_NEAR(rls.estimate()(1), expected(1), 1e-9 * kBeta);
}

PT_TEST(Rls, ForgettingFactorTracksAChangedMaterial) {
  // The material hardens after a quarter of the data; with rho < 1 the estimate equals the
  // exponentially weighted batch solution (weights rho^(K-1-i)) and is much closer to the new
  // material than the plain (rho = 1) least squares, which averages both materials.
  const double rho = 0.98;
  const double alpha_new = 3000.0;
  const double beta_new = 25.0;
  plantar::RlsConfig<double> cfg;
  cfg.forgetting_factor = rho;
  plantar::KelvinVoigtRls<double> rls(cfg);
  plantar::KelvinVoigtRls<double> no_forgetting;
  Batch batch;
  const int n = 400;  // same on the MCU: 300 samples after the change, 0.98^300 = 0.0023
  for (int i = 0; i < n; ++i) {
    const bool hardened = i >= n / 4;
    const Vec2 s = penetration_state(i);
    const double f = (hardened ? alpha_new : kAlpha) * s(0) + (hardened ? beta_new : kBeta) * s(1);
    rls.add_sample(s, f);
    no_forgetting.add_sample(s, f);
    batch.add(s, f, std::pow(rho, n - 1 - i));
  }
  const Vec2 expected = batch.solve(0.0);
  PT_EXPECT_NEAR(rls.estimate()(0), expected(0), 1e-8 * alpha_new);
  PT_EXPECT_NEAR(rls.estimate()(1), expected(1), 1e-8 * beta_new);
  // Force prediction error over the last 100 samples (new material only).
  double sq_forgetting = 0.0;
  double sq_plain = 0.0;
  for (int i = n - 100; i < n; ++i) {
    const Vec2 s = penetration_state(i);
    const double f = alpha_new * s(0) + beta_new * s(1);
    sq_forgetting += (rls.predict(s) - f) * (rls.predict(s) - f);
    sq_plain += (no_forgetting.predict(s) - f) * (no_forgetting.predict(s) - f);
  }
  PT_EXPECT_LT(sq_forgetting, 0.01 * sq_plain);  // RMS error ten times smaller
}

PT_TEST(Rls, PoorExcitationKeepsPreviousEstimate) {
  plantar::KelvinVoigtRls<double> rls;
  // Samples along one direction: S S^T is rank one, no estimate yet.
  for (int i = 1; i <= 5; ++i) {
    PT_EXPECT_FALSE(rls.add_sample(Vec2(0.001 * i, 0.002 * i), 3.0 * i));
  }
  PT_EXPECT_FALSE(rls.has_estimate());
  PT_EXPECT_TRUE(rls.status() == plantar::RlsStatus::kIllConditioned);
  PT_EXPECT_TRUE(rls.estimate().allFinite());
  // One sample in another direction makes it identifiable.
  PT_EXPECT_TRUE(rls.add_sample(Vec2(0.001, -0.5), kAlpha * 0.001 - kBeta * 0.5));
  PT_EXPECT_TRUE(rls.has_estimate());
}

PT_TEST(Rls, NonFiniteSampleIsRejectedAndStateKept) {
  plantar::KelvinVoigtRls<double> rls;
  for (int i = 0; i < 50; ++i) {
    const Vec2 s = penetration_state(i);
    rls.add_sample(s, kAlpha * s(0) + kBeta * s(1));
  }
  const Vec2 before = rls.estimate();
  const Eigen::Matrix2d info_before = rls.information();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PT_EXPECT_FALSE(rls.add_sample(Vec2(nan, 0.1), 1.0));
  PT_EXPECT_TRUE(rls.status() == plantar::RlsStatus::kRejectedSample);
  PT_EXPECT_FALSE(rls.add_sample(Vec2(0.01, 0.1), std::numeric_limits<double>::infinity()));
  PT_EXPECT_EQ(rls.samples(), 50U);
  PT_EXPECT_EQ(rls.estimate()(0), before(0));
  PT_EXPECT_EQ(rls.estimate()(1), before(1));
  PT_EXPECT_TRUE(rls.information() == info_before);
}

PT_TEST(Rls, InvalidConfigIsReported) {
  plantar::RlsConfig<double> cfg;
  cfg.forgetting_factor = 1.5;
  plantar::KelvinVoigtRls<double> rls(cfg);
  PT_EXPECT_TRUE(rls.status() == plantar::RlsStatus::kInvalidConfig);
  PT_EXPECT_FALSE(rls.add_sample(Vec2(0.01, 0.1), 1.0));
  PT_EXPECT_FALSE(rls.has_estimate());
}
