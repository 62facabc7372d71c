// The quasi-inertial filter in Q30 integers (common/quasi_inertial_fixed.hpp), against the same
// filter in double (quasi_inertial_filter.hpp) on the same samples: tumbling motion with linear
// acceleration, start-up mean and low-pass, rest bias, in-motion bias, saturation, settings.
// Host and both MCUs.
#include <cmath>
#include <cstdint>

#include "plantar/common/quasi_inertial_filter.hpp"
#include "plantar/common/quasi_inertial_fixed.hpp"
#include "plantar_test.hpp"

namespace {

using plantar::QuasiInertialFilter;
using plantar::QuasiInertialFixed;
using plantar::QuasiInertialFixedSettings;
using plantar::QuasiInertialSettings;
using plantar::Quaternion;
using Vec3 = Eigen::Matrix<double, 3, 1>;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kGyroUnit = 1e-5;   // rad/s per integer
constexpr double kAccelUnit = 1e-3;  // m/s² per integer

double up_angle(const Quaternion<double>& a, const Quaternion<double>& b) {
  const auto up = [](const Quaternion<double>& q) {
    return Vec3(2 * (q.x * q.z - q.w * q.y), 2 * (q.w * q.x + q.y * q.z),
                q.w * q.w - q.x * q.x - q.y * q.y + q.z * q.z)
        .normalized();
  };
  return std::acos(std::fmin(1.0, up(a).dot(up(b))));
}

QuasiInertialFixedSettings fixed_settings(const QuasiInertialSettings<float>& s) {
  return {s, static_cast<float>(kGyroUnit), static_cast<float>(kAccelUnit)};
}

// Both filters fed the same integer samples (the double one their exact values).
struct Pair {
  QuasiInertialFilter<double> ref;
  QuasiInertialFixed fixed;
  explicit Pair(const QuasiInertialSettings<float>& s) {
    QuasiInertialSettings<double> d;
    d.sample_rate_Hz = s.sample_rate_Hz;
    d.accel_time_constant_s = s.accel_time_constant_s;
    d.bias_limit_rad_s = s.bias_limit_rad_s;
    d.rest_gyro_rad_s = s.rest_gyro_rad_s;
    d.rest_accel_mps2 = s.rest_accel_mps2;
    d.rest_min_s = s.rest_min_s;
    d.rest_filter_time_constant_s = s.rest_filter_time_constant_s;
    d.motion_bias_time_constant_s = s.motion_bias_time_constant_s;
    d.motion_gate_rad_s = s.motion_gate_rad_s;
    d.accel_range_mps2 = s.accel_range_mps2;
    d.gyro_range_rad_s = s.gyro_range_rad_s;
    ref.configure(d);
    fixed.configure(fixed_settings(s));
    ref.reset_to(Quaternion<double>::identity());
    fixed.reset_to(Quaternion<float>::identity());
  }
  void update(const Vec3& gyro, const Vec3& accel) {
    std::int32_t g[3], a[3];
    Vec3 gq, aq;
    for (int i = 0; i < 3; ++i) {
      g[i] = static_cast<std::int32_t>(std::lround(gyro[i] / kGyroUnit));
      a[i] = static_cast<std::int32_t>(std::lround(accel[i] / kAccelUnit));
      gq[i] = g[i] * kGyroUnit;
      aq[i] = a[i] * kAccelUnit;
    }
    ref.update_imu(gq, aq);
    fixed.update(g, a);
  }
  double inclination_difference() const {
    return up_angle(ref.quaternion(), fixed.quaternion().cast<double>());
  }
};

}  // namespace

// 40 s at 200 Hz: tumbling at up to 2 rad/s (the in-motion bias update gated on and off), with
// 0.3 g of linear acceleration and a 0.5 °/s bias. The integer filter stays within 0.01° of the
// double one in inclination, and its bias estimate within 0.01 °/s.
PT_TEST(QuasiInertialFixed, FollowsTheDoubleFilterThroughMotion) {
  QuasiInertialSettings<float> s;
  s.sample_rate_Hz = 200.0f;
  s.motion_bias_time_constant_s = 10.0f;  // fast enough to move in 40 s
  Pair p(s);
  Quaternion<double> truth = Quaternion<double>::identity();
  const double dt = 1.0 / 200;
  const Vec3 bias(0.5 * kDeg, -0.3 * kDeg, 0.2 * kDeg);
  double worst = 0;
  for (int k = 0; k < 40 * 200; ++k) {
    const double t = k * dt;
    const Vec3 w(2.0 * std::sin(0.7 * t), 1.2 * std::cos(0.45 * t), 0.8 * std::sin(0.3 * t + 1));
    truth =
        (truth * Quaternion<double>::from_axis_angle(w.normalized(), w.norm() * dt)).normalized();
    const Vec3 lin(2.9 * std::sin(2 * 3.14159 * 1.3 * t), 1.5 * std::cos(2 * 3.14159 * 0.9 * t), 0);
    const Vec3 accel = truth.conjugate().rotate(Vec3(0, 0, 9.81) + lin);
    p.update(w + bias, accel);
    worst = std::fmax(worst, p.inclination_difference());
  }
  PT_EXPECT_LT(worst, 0.01 * kDeg);
  for (int i = 0; i < 3; ++i) {
    PT_EXPECT_NEAR(static_cast<double>(p.fixed.bias_estimate(i)) * kGyroUnit,
                   p.ref.bias_estimate_rad_s()[i], 0.01 * kDeg);
  }
  PT_EXPECT_GT(std::fabs(p.ref.bias_estimate_rad_s().x()), 0.01 * kDeg);  // it did move
}

// Still with a 1.5 °/s bias: both detect rest and converge to it.
PT_TEST(QuasiInertialFixed, LearnsTheBiasAtRestAsTheDoubleFilter) {
  QuasiInertialSettings<float> s;
  s.sample_rate_Hz = 500.0f;
  Pair p(s);
  const Vec3 bias(1.5 * kDeg, -1.0 * kDeg, 0.7 * kDeg);
  const Vec3 accel = Vec3(0.1, -0.2, 1.0).normalized() * 9.81;
  for (int k = 0; k < 6 * 500; ++k) {
    p.update(bias, accel);
  }
  PT_EXPECT_TRUE(p.fixed.status().rest_detected);
  PT_EXPECT_TRUE(p.ref.status().rest_detected);
  for (int i = 0; i < 3; ++i) {
    PT_EXPECT_NEAR(static_cast<double>(p.fixed.bias_estimate(i)) * kGyroUnit, bias[i],
                   0.005 * kDeg);
  }
  PT_EXPECT_LT(p.inclination_difference(), 0.001 * kDeg);
}

// Saturation as the float filter: the accelerometer at its range is skipped (gyro only), the gyro
// at its range restarts the low-pass; an all-zero accelerometer is "none".
PT_TEST(QuasiInertialFixed, SaturationAndAbsentAccelerometer) {
  QuasiInertialSettings<float> s;
  s.sample_rate_Hz = 200.0f;
  s.accel_range_mps2 = 19.6f;
  s.gyro_range_rad_s = 30.0f;
  QuasiInertialFixed f, gyro_only;
  PT_ASSERT_TRUE(f.configure(fixed_settings(s)));
  PT_ASSERT_TRUE(gyro_only.configure(fixed_settings(s)));
  f.reset_to(Quaternion<float>::identity());
  gyro_only.reset_to(Quaternion<float>::identity());
  const std::int32_t w[3] = {10000, -20000, 5000};
  const std::int32_t saturated[3] = {19600, 0, 9810}, none[3] = {0, 0, 0};
  f.update(w, saturated);
  gyro_only.update(w, none);
  PT_EXPECT_TRUE(f.status().accel_saturated);
  PT_EXPECT_EQ(f.status().accel_saturated_samples, 1u);
  const Quaternion<float> a = f.quaternion(), b = gyro_only.quaternion();
  PT_EXPECT_EQ(a.w, b.w);
  PT_EXPECT_EQ(a.x, b.x);
  PT_EXPECT_EQ(a.z, b.z);
  const std::int32_t spin[3] = {-3000000, 0, 0}, level[3] = {0, 0, 9810}, zero[3] = {0, 0, 0};
  f.update(spin, level);
  PT_EXPECT_TRUE(f.status().gyro_saturated);
  PT_EXPECT_EQ(f.status().gyro_saturated_samples, 1u);
  f.update(zero, level);  // the restarted mean levels the estimate at once
  PT_EXPECT_LT(up_angle(f.quaternion().cast<double>(), Quaternion<double>::identity()),
               0.001 * kDeg);
}

PT_TEST(QuasiInertialFixed, RefusesSettingsItCannotCarry) {
  QuasiInertialFixed f;
  QuasiInertialFixedSettings s;
  s.gyro_rad_s_per_unit = 0.0f;
  PT_EXPECT_FALSE(f.configure(s));
  s = {};
  s.accel_mps2_per_unit = -1.0f;
  PT_EXPECT_FALSE(f.configure(s));
  s = {};
  s.filter.accel_time_constant_s = 0.0f;  // the float filter refuses it too
  PT_EXPECT_FALSE(f.configure(s));
  s = {};
  s.gyro_rad_s_per_unit = 1e-30f;  // half angle per unit below what a Q30 constant carries
  PT_EXPECT_FALSE(f.configure(s));
  PT_EXPECT_EQ(f.settings().gyro_rad_s_per_unit, 1.0f);
}
