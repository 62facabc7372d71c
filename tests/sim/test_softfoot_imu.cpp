// The SoftFoot IMU board stand-in (sim/softfoot_imu.hpp): ideal IMUs report the body angles,
// noisy ones scatter less than a single accelerometer sample would, mounting errors are constant
// per device, the start-up average finds the gyro bias, and the output is Q15 like the CAN frames.
#include <gtest/gtest.h>

#include <cmath>

#include "plantar/common/softfoot_model.hpp"
#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_params.hpp"

namespace {

using namespace plantar;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

sim::SoftFootParams default_params() {
  return sim::load_softfoot_params(sim::default_softfoot_config_path());
}

softfoot::BodyAngles sample_posture() {
  softfoot::BodyAngles a{};
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    a[b] = (b % 2 == 0 ? 1.0 : -1.0) * (2.0 + 3.0 * b) * kDeg;  // -35° .. +35°
  }
  return a;
}

double measured_angle(const softfoot::ImuFrame& f, int imu) {
  return softfoot::imu_sagittal_angle(f.orientation[imu]).angle_rad;
}

double true_angle(const sim::SoftFootParams& p, const softfoot::BodyAngles& a, int imu) {
  return a[p.model.imus[imu].body] + p.model.imus[imu].mounting_angle_rad;
}

TEST(SoftFootImu, IdealImusReportTheBodyAnglesAtAnyHeading) {
  auto p = default_params();
  p.imu.accel_noise_ug_per_sqrtHz = 0;
  p.imu.gyro_noise_deg_s_per_sqrtHz = 0;
  p.imu.gyro_bias_max_deg_s = 0;
  p.imu.mounting_error_max_deg = 0;
  const auto angles = sample_posture();
  // Madgwick's normalised gradient step moves beta / fs per sample even at the fixed point (a
  // limit cycle of about that amplitude); plus the accelerometer's and Q15's resolution.
  const double tolerance =
      2.0 * p.imu.madgwick_beta / p.imu.sample_rate_Hz + 1.0 / p.imu.accel_lsb_per_g + 1.0 / 32768;
  for (const double heading : {0.0, 0.7, -2.5}) {
    sim::SoftFootImuSimulator imus(p, 1, heading);
    imus.start_up(angles);
    const auto frame = imus.measure(angles, 0.5);
    EXPECT_EQ(frame.time_s, 0.5);
    for (int i = 0; i < softfoot::kImuCount; ++i) {
      ASSERT_TRUE(frame.valid[i]);
      EXPECT_NEAR(measured_angle(frame, i), true_angle(p, angles, i), tolerance) << i;
    }
    const auto ideal = sim::SoftFootImuSimulator::ideal_frame(p.model, angles, heading);
    for (int i = 0; i < softfoot::kImuCount; ++i) {
      EXPECT_NEAR(measured_angle(ideal, i), true_angle(p, angles, i), 1e-12) << i;
    }
  }
}

TEST(SoftFootImu, OutputIsUnitQ15) {
  sim::SoftFootImuSimulator imus(default_params(), 2);
  const auto angles = sample_posture();
  imus.start_up(angles);
  const auto frame = imus.measure(angles, 0);
  for (const auto& q : frame.orientation) {
    EXPECT_NEAR(q.norm(), 1.0, 1e-4);
    EXPECT_GE(q.w, 0.0);
    for (const double c : {q.w, q.x, q.y, q.z}) {
      EXPECT_EQ(c * 32768.0, std::round(c * 32768.0));
    }
  }
}

TEST(SoftFootImu, StartUpAverageFindsTheGyroBias) {
  const auto p = default_params();
  sim::SoftFootImuSimulator imus(p, 3);
  imus.start_up(sample_posture());
  // Averaging N samples of sigma = density * sqrt(bandwidth) leaves sigma / sqrt(N); the 16.4
  // LSB/(°/s) quantisation is dithered by that noise.
  const double n = p.imu.gyro_bias_calibration_s * p.imu.sample_rate_Hz;
  const double sigma =
      p.imu.gyro_noise_deg_s_per_sqrtHz * kDeg * std::sqrt(p.imu.noise_bandwidth_Hz / n);
  double largest_bias = 0;
  for (const auto& d : imus.devices()) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(d.board_bias_estimate_rad_s[i], d.gyro_bias_rad_s[i], 5 * sigma + 1e-4);
      largest_bias = std::max(largest_bias, std::abs(d.gyro_bias_rad_s[i]));
    }
  }
  EXPECT_GT(largest_bias, 2.0 * kDeg);  // the biases were there to find (up to 5 °/s)
}

TEST(SoftFootImu, NoiseScattersLessThanOneAccelerometerSampleAndMountingIsConstant) {
  const auto p = default_params();
  sim::SoftFootImuSimulator imus(p, 4);
  const auto angles = sample_posture();
  imus.start_up(angles);
  constexpr int kRuns = 12;
  std::array<double, softfoot::kImuCount> sum{}, sum2{};
  for (int r = 0; r < kRuns; ++r) {
    const auto frame = imus.measure(angles, r);
    for (int i = 0; i < softfoot::kImuCount; ++i) {
      const double e = measured_angle(frame, i) - true_angle(p, angles, i);
      sum[i] += e;
      sum2[i] += e * e;
    }
  }
  // One accelerometer sample's tilt noise: sigma_a / g.
  const double single_sample_rad =
      p.imu.accel_noise_ug_per_sqrtHz * 1e-6 * std::sqrt(p.imu.noise_bandwidth_Hz);
  double spread_of_offsets = 0;
  for (int i = 0; i < softfoot::kImuCount; ++i) {
    const double mean = sum[i] / kRuns;
    const double sd = std::sqrt(std::max(0.0, sum2[i] / kRuns - mean * mean));
    EXPECT_GT(sd, 0.0) << i;
    EXPECT_LT(sd, 0.5 * single_sample_rad) << i;
    // The in-plane mounting error is at most 2° about each axis.
    EXPECT_LT(std::abs(mean), p.imu.mounting_error_max_deg * kDeg * 1.3) << i;
    spread_of_offsets = std::max(spread_of_offsets, std::abs(mean));
  }
  EXPECT_GT(spread_of_offsets, 0.3 * kDeg);  // mounting errors are present
}

TEST(SoftFootImu, SameSeedSameFrames) {
  const auto p = default_params();
  const auto angles = sample_posture();
  sim::SoftFootImuSimulator a(p, 9), b(p, 9), c(p, 10);
  for (auto* s : {&a, &b, &c}) {
    s->start_up(angles);
  }
  const auto fa = a.measure(angles, 0), fb = b.measure(angles, 0), fc = c.measure(angles, 0);
  bool differs = false;
  for (int i = 0; i < softfoot::kImuCount; ++i) {
    EXPECT_EQ(fa.orientation[i].w, fb.orientation[i].w);
    EXPECT_EQ(fa.orientation[i].y, fb.orientation[i].y);
    differs = differs || fa.orientation[i].y != fc.orientation[i].y;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
