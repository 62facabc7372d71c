// The quasi-inertial filter (common/quasi_inertial_filter.hpp, the IMU board's "robust" mode):
// strapdown integration against the closed-form rotation, the first accelerometer sample levels
// the estimate, linear accelerations are attenuated as a second-order low-pass predicts (bounds
// from the filter's transfer function, not from its output), the bias is learnt at rest and
// weakly in slow motion but never in fast motion, saturated and non-finite samples. Host and both
// MCUs.
#include <cmath>

#include "plantar/common/madgwick.hpp"
#include "plantar/common/quasi_inertial_filter.hpp"
#include "plantar_test.hpp"

namespace {

using plantar::Madgwick;
using plantar::QuasiInertialFilter;
using plantar::QuasiInertialSettings;
using plantar::Quaternion;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = 9.81;

// Angle between the estimate's gravity (R^T e_z) and the true one, both in the sensor frame.
template <typename T>
double inclination_error(const Quaternion<T>& q, const Vec3<double>& true_up) {
  const Quaternion<double> d = q.template cast<double>();
  const Vec3<double> v(2 * (d.x * d.z - d.w * d.y), 2 * (d.w * d.x + d.y * d.z),
                       d.w * d.w - d.x * d.x - d.y * d.y + d.z * d.z);
  return std::acos(std::fmin(1.0, v.normalized().dot(true_up.normalized())));
}

QuasiInertialSettings<double> settings(double rate) {
  QuasiInertialSettings<double> s;
  s.sample_rate_Hz = rate;
  return s;
}

double component_difference(const Quaternion<double>& a, const Quaternion<double>& b) {
  const double sign = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < 0 ? -1.0 : 1.0;
  return std::fabs(a.w - sign * b.w) + std::fabs(a.x - sign * b.x) + std::fabs(a.y - sign * b.y) +
         std::fabs(a.z - sign * b.z);
}

}  // namespace

// Gyro only (no accelerometer): a constant rate about a tilted axis for 2 s gives
// q0 ⊗ (cos(|w|t/2), sin(|w|t/2) w/|w|), whatever the step count.
PT_TEST(QuasiInertialFilter, StrapdownMatchesTheClosedFormRotation) {
  QuasiInertialFilter<double> f;
  PT_ASSERT_TRUE(f.configure(settings(200)));
  const Quaternion<double> q0 = Quaternion<double>::from_axis_angle(Vec3<double>(1, 0, 0), 0.3);
  f.reset_to(q0);
  const Vec3<double> w(2.0, -1.0, 3.0);  // 3.74 rad/s
  for (int k = 0; k < 400; ++k) {
    PT_ASSERT_TRUE(f.update_imu(w, Vec3<double>::Zero()));
  }
  const Quaternion<double> want =
      q0 * Quaternion<double>::from_axis_angle(w.normalized(), w.norm() * 2.0);
  PT_EXPECT_LT(component_difference(f.quaternion(), want), 1e-9);
}

// The low-pass starts from the running mean: one still sample levels a 40° wrong start.
PT_TEST(QuasiInertialFilter, TheFirstSampleLevelsTheEstimate) {
  QuasiInertialFilter<double> f;
  PT_ASSERT_TRUE(f.configure(settings(100)));
  f.reset_to(Quaternion<double>::from_axis_angle(Vec3<double>(0.6, 0.8, 0), 40 * kDeg));
  const Vec3<double> up = Vec3<double>(0.2, -0.3, 1.0).normalized();
  f.update_imu(Vec3<double>::Zero(), up * kG);
  PT_EXPECT_LT(inclination_error(f.quaternion(), up), 1e-7);  // acos resolves 1.5e-8 near 0
}

// After the start-up mean (tau = 3 s), a 0.3 g lateral acceleration for 0.5 s: a second-order
// low-pass with cutoff w_c = sqrt(2)/tau moves its output by at most w_c² t²/2 = 2.8 % of the
// step, i.e. of the 16.7° apparent tilt: < 0.5°. Madgwick (beta 0.1) turns toward it at up to
// 0.1 rad/s: several degrees.
PT_TEST(QuasiInertialFilter, ALateralAccelerationMovesItAsTheLowPassPredicts) {
  QuasiInertialFilter<double> f;
  PT_ASSERT_TRUE(f.configure(settings(200)));
  f.reset_to(Quaternion<double>::identity());
  Madgwick<double> plain(plantar::MadgwickSettings<double>{0.1, 200});
  plain.reset_to(Quaternion<double>::identity());
  const Vec3<double> up(0, 0, 1);
  for (int k = 0; k < 800; ++k) {  // 4 s still: past the 3 s start-up mean
    f.update_imu(Vec3<double>::Zero(), up * kG);
    plain.update_imu(Vec3<double>::Zero(), up * kG);
  }
  const double tilt = std::atan(0.3);
  const double wc = std::sqrt(2.0) / 3.0;
  const double bound = wc * wc * 0.25 / 2.0 * tilt;
  double worst = 0, worst_plain = 0;
  for (int k = 0; k < 100; ++k) {
    const Vec3<double> a(0.3 * kG, 0, kG);
    f.update_imu(Vec3<double>::Zero(), a);
    plain.update_imu(Vec3<double>::Zero(), a);
    worst = std::fmax(worst, inclination_error(f.quaternion(), up));
    worst_plain = std::fmax(worst_plain, inclination_error(plain.quaternion(), up));
  }
  PT_EXPECT_LT(worst, bound * 1.05);
  PT_EXPECT_GT(worst, bound * 0.5);  // it does respond: a low-pass, not a rejection
  PT_EXPECT_GT(worst_plain, 2.0 * kDeg);
}

// Turning at 1 rad/s about x with a 2 Hz, 0.5 g shake along x and y: once the start-up mean has
// given way to the low-pass (its error, up to A/(w t), decays with tau), the estimate keeps the
// inclination: the shake is attenuated by (w_c/w)² ~ 1.4e-3, ~0.04°.
PT_TEST(QuasiInertialFilter, KeepsTheInclinationWhileTurningAndShaken) {
  QuasiInertialFilter<double> f;
  const double rate = 200, dt = 1.0 / rate, w = 1.0;
  PT_ASSERT_TRUE(f.configure(settings(rate)));
  f.reset_to(Quaternion<double>::identity());
  double worst = 0;
  for (int k = 1; k <= 20 * 200; ++k) {
    const double t = k * dt;
    const Vec3<double> up(0, std::sin(w * t), std::cos(w * t));  // R^T e_z, roll = w t
    const double shake = 0.5 * kG * std::sin(2 * kPi * 2.0 * t);
    const Vec3<double> a = up * kG + Vec3<double>(shake, 0.5 * shake, 0);
    f.update_imu(Vec3<double>(w, 0, 0), a);
    if (t > 15.0) {
      worst = std::fmax(worst, inclination_error(f.quaternion(), up));
    }
  }
  PT_EXPECT_LT(worst, 0.1 * kDeg);
}

// Still, tilted, with a constant bias of (1, -1.5, 0.5) °/s: rest is detected after 1.5 s and
// the estimate converges to the bias on all three axes (at rest even the one along gravity).
PT_TEST(QuasiInertialFilter, LearnsTheBiasAtRest) {
  QuasiInertialFilter<double> f;
  PT_ASSERT_TRUE(f.configure(settings(200)));
  const Vec3<double> up = Vec3<double>(0.3, -0.2, 1.0).normalized();
  PT_ASSERT_TRUE(f.initialise_from_accel(up));
  const Vec3<double> bias = Vec3<double>(1.0, -1.5, 0.5) * kDeg;
  for (int k = 0; k < 280; ++k) {  // 1.4 s: not yet at rest
    f.update_imu(bias, up * kG);
  }
  PT_EXPECT_FALSE(f.status().rest_detected);
  for (int k = 0; k < 2000; ++k) {
    f.update_imu(bias, up * kG);
  }
  PT_EXPECT_TRUE(f.status().rest_detected);
  PT_EXPECT_LT((f.bias_estimate_rad_s() - bias).norm(), 1e-3 * kDeg);
}

// Fast motion (3 rad/s, above the 1 rad/s gate) with walking-like accelerations and no bias:
// the estimate stays exactly zero (the issue-27 failure was a bias running to its clamp here).
// Slow motion (0.3 rad/s about a vertical axis) with a 0.5 °/s bias across gravity: the weak
// update (tau 100 s) learns most of it in 300 s and never passes it.
PT_TEST(QuasiInertialFilter, BiasInMotionIsGatedAndWeak) {
  QuasiInertialFilter<double> f;
  const double rate = 100, dt = 1.0 / rate;
  PT_ASSERT_TRUE(f.configure(settings(rate)));
  f.reset_to(Quaternion<double>::identity());
  for (int k = 1; k <= 30 * 100; ++k) {
    const double t = k * dt, w = 3.0;
    const Vec3<double> up(0, std::sin(w * t), std::cos(w * t));
    const Vec3<double> a = up * kG + Vec3<double>(3.0 * std::sin(2 * kPi * 1.7 * t), 0, 0);
    f.update_imu(Vec3<double>(w, 0, 0), a);
  }
  PT_EXPECT_EQ(f.bias_estimate_rad_s().norm(), 0.0);
  const Vec3<double> bias(0.5 * kDeg, 0, 0);
  double worst_overshoot = 0;
  for (int k = 1; k <= 300 * 100; ++k) {
    const Vec3<double> w(0, 0, 0.3 * (std::sin(2 * kPi * 0.05 * k * dt) > 0 ? 1 : -1));
    f.update_imu(w + bias, Vec3<double>(0, 0, kG));
    worst_overshoot = std::fmax(worst_overshoot, f.bias_estimate_rad_s().x() - bias.x());
  }
  PT_EXPECT_GT(f.bias_estimate_rad_s().x(), 0.7 * bias.x());
  PT_EXPECT_LT(worst_overshoot, 0.1 * bias.x());
  PT_EXPECT_LT(std::fabs(f.bias_estimate_rad_s().y()), 0.1 * bias.x());
  PT_EXPECT_LT(inclination_error(f.quaternion(), Vec3<double>(0, 0, 1)), 0.5 * kDeg);
}

// An accelerometer axis at its range: counted, and the sample is gyro only (the state equals a
// filter fed no accelerometer). A gyro axis at its range: counted, rest detection restarts, and
// the low-pass restarts from the mean (the next sample levels the estimate again).
PT_TEST(QuasiInertialFilter, SaturatedSamplesAreFlaggedAndNotTakenAsTruth) {
  QuasiInertialSettings<double> s = settings(200);
  s.accel_range_mps2 = 2 * kG;
  s.gyro_range_rad_s = 34.9;
  QuasiInertialFilter<double> f, gyro_only;
  PT_ASSERT_TRUE(f.configure(s));
  PT_ASSERT_TRUE(gyro_only.configure(s));
  f.reset_to(Quaternion<double>::identity());
  gyro_only.reset_to(Quaternion<double>::identity());
  const Vec3<double> w(0.1, 0.2, 0.3);
  PT_EXPECT_TRUE(f.update_imu(w, Vec3<double>(2 * kG, 0, kG)));
  gyro_only.update_imu(w, Vec3<double>::Zero());
  PT_EXPECT_TRUE(f.status().accel_saturated);
  PT_EXPECT_EQ(f.status().accel_saturated_samples, 1u);
  PT_EXPECT_EQ(component_difference(f.quaternion(), gyro_only.quaternion()), 0.0);
  for (int k = 0; k < 800; ++k) {  // the rest low-passes settle (~1.5 s), then 1.5 s of rest
    f.update_imu(Vec3<double>::Zero(), Vec3<double>(0, 0, kG));
  }
  PT_EXPECT_TRUE(f.status().rest_detected);
  f.update_imu(Vec3<double>(-34.9, 0, 0), Vec3<double>(0, 0, kG));  // 10° in one sample
  PT_EXPECT_TRUE(f.status().gyro_saturated);
  PT_EXPECT_FALSE(f.status().rest_detected);
  PT_EXPECT_EQ(f.status().gyro_saturated_samples, 1u);
  // Without the restart the old mean would hold the estimate ~10° off for seconds; with it the
  // next sample levels it, up to the step the small rest-learnt bias turns (|b| T / 2).
  f.update_imu(Vec3<double>::Zero(), Vec3<double>(0, 0, kG));
  PT_EXPECT_LT(inclination_error(f.quaternion(), Vec3<double>(0, 0, 1)), 1e-5);
}

PT_TEST(QuasiInertialFilter, NonFiniteInputIsSkippedAndCountedAndBadSettingsRefused) {
  QuasiInertialFilter<float> f;
  f.reset_to(Quaternion<float>{0.9f, 0.1f, 0.2f, 0.3f});
  f.update_imu(Vec3<float>(0.1f, 0, 0), Vec3<float>(0, 1, 9));
  const Quaternion<float> before = f.quaternion();
  PT_EXPECT_FALSE(f.update_imu(Vec3<float>(NAN, 0, 0), Vec3<float>(0, 0, 1)));
  PT_EXPECT_FALSE(f.update_imu(Vec3<float>(0, 0, 0), Vec3<float>(INFINITY, 0, 1)));
  PT_EXPECT_FALSE(f.update_imu(Vec3<float>(0, 0, 0), Vec3<float>(3e38f, 3e38f, 0)));  // |a|² inf
  PT_EXPECT_EQ(f.quaternion().w, before.w);
  PT_EXPECT_EQ(f.quaternion().x, before.x);
  PT_EXPECT_EQ(f.status().rejected_samples, 3u);
  QuasiInertialSettings<float> bad;
  bad.accel_time_constant_s = 0.0f;
  PT_EXPECT_FALSE(f.configure(bad));
  bad = {};
  bad.motion_bias_time_constant_s = -1.0f;
  PT_EXPECT_FALSE(f.configure(bad));
  bad = {};
  bad.sample_rate_Hz = NAN;
  PT_EXPECT_FALSE(f.configure(bad));
  PT_EXPECT_EQ(f.settings().accel_time_constant_s, 3.0f);
}
