// The IMU board's improved 6-axis orientation filter (mode "robust"), built from the published
// ideas of VQF (D. Laidig, T. Seel, "VQF: Highly accurate IMU orientation estimation with bias
// estimation and magnetic disturbance rejection", Information Fusion 91, 2023; DESIGN.md §9.6).
// Written from the paper's description, not from its code:
//
//  1. Strapdown integration: q_gyr <- q_gyr ⊗ exp(½ (w - b) T). q_gyr is the orientation of the
//     sensor in an almost-inertial frame I, which only drifts with the gyro error.
//  2. The accelerometer is rotated into I, a_I = R(q_gyr) a, and low-pass filtered there (second
//     order, Butterworth-like, cutoff sqrt(2)/(2 pi tau)). In I gravity is (almost) constant while
//     the sensor turns, so the filter averages linear acceleration out without smearing gravity.
//     For the first tau seconds after a (re)start the output is the running mean of a_I instead
//     (no start-up transient).
//  3. Inclination correction: q_acc (I -> earth frame E, z up) is rotated each sample by the
//     smallest rotation that makes R(q_acc) lp(a_I) vertical. The estimate is q = q_acc ⊗ q_gyr.
//     No accelerometer sample is compared with the estimate, rejected or weighted by it: the
//     low-pass filter alone decides how much a sample counts (its time constant, tau).
//  4. Gyro bias b: at detected rest (gyro and accelerometer within rest_gyro / rest_accel of
//     their own low-passed values for rest_min_s, and the low-passed gyro within bias_limit)
//     b follows the low-passed gyro with time constant rest_filter_time_constant_s. In motion, a
//     weak update only while |w| < motion_gate_rad_s: the inclination correction rate w_c (E
//     frame, horizontal) is what a bias error e leaves behind (w_c = -(R e)_xy in steady state),
//     so b += -(T / motion_bias_time_constant_s) clip(R^T w_c, ±bias_limit). b is clipped to
//     ±bias_limit per axis. The bias along gravity is not observable in motion.
//
// Bad input: a non-finite gyro or accelerometer skips the sample with the state untouched and
// counts it (status().rejected_samples). Saturation (the ranges in the settings; 0 = not
// checked): an accelerometer axis at |a_i| >= accel_range skips the accelerometer part (gyro
// only) and counts; a gyro axis at |w_i| >= gyro_range is integrated as measured (the true rate
// is at least that) but the estimate is no longer trusted: the accelerometer low-pass restarts
// from its running mean, rest detection restarts, and it counts. An all-zero accelerometer means
// "no accelerometer" (the board's saturated samples). Units: gyro rad/s, accelerometer m/s²
// (the rest threshold is in m/s²; the correction itself is scale-free).
// Firmware subset: no heap, no exceptions. One update: no sin/cos, two square roots and two
// divisions (normalising the filtered gravity, the correction), one more division per sample
// while the start-up mean runs; quaternions are renormalised without either (normalized_fast).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "plantar/common/madgwick.hpp"
#include "plantar/common/quaternion.hpp"

namespace plantar {

// Defaults, chosen once: VQF's published defaults where it has the parameter (tau_acc 3 s, bias
// clip 2 °/s, rest 2 °/s / 0.5 m/s² for 1.5 s, rest filter 0.5 s); the in-motion bias update is
// this filter's own, set weak a priori (100 s, below 1 rad/s). None was tuned on the real
// recordings (experiment imu-accuracy shows the tau sweep there for orientation only).
// config/imu_board.toml carries the same values for the board, on every board.
template <typename T>
struct QuasiInertialSettings {
  T sample_rate_Hz{T(1000)};
  T accel_time_constant_s{T(3)};          // tau: low-pass of a_I
  T bias_limit_rad_s{T(0.034906585)};     // 2 °/s per axis
  T rest_gyro_rad_s{T(0.034906585)};      // 2 °/s deviation from the low-passed gyro
  T rest_accel_mps2{T(0.5)};              // deviation from the low-passed accelerometer
  T rest_min_s{T(1.5)};                   // rest must last this long
  T rest_filter_time_constant_s{T(0.5)};  // rest detection low-pass, and the rest bias update
  T motion_bias_time_constant_s{T(100)};  // weak in-motion bias update; 0 = off
  T motion_gate_rad_s{T(1)};              // in-motion update only below this rate
  T accel_range_mps2{T(0)};               // saturation threshold per axis; 0 = not checked
  T gyro_range_rad_s{T(0)};               // saturation threshold per axis; 0 = not checked
};

template <typename T>
struct QuasiInertialStatus {
  bool rest_detected{false};
  bool accel_saturated{false};               // the latest sample's accelerometer was at its range
  bool gyro_saturated{false};                // the latest sample's gyro was at its range
  std::uint32_t rejected_samples{0};         // non-finite inputs (saturates)
  std::uint32_t accel_saturated_samples{0};  // (saturates)
  std::uint32_t gyro_saturated_samples{0};   // (saturates)
};

template <typename T>
class QuasiInertialFilter {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  QuasiInertialFilter() { configure(QuasiInertialSettings<T>{}); }

  // false (old settings kept) unless every value is finite, the rate, tau, rest_min and the rest
  // time constant > 0 and the rest >= 0.
  bool configure(const QuasiInertialSettings<T>& s) {
    const T positive[] = {s.sample_rate_Hz, s.accel_time_constant_s, s.rest_min_s,
                          s.rest_filter_time_constant_s};
    const T non_negative[] = {
        s.bias_limit_rad_s,  s.rest_gyro_rad_s,  s.rest_accel_mps2, s.motion_bias_time_constant_s,
        s.motion_gate_rad_s, s.accel_range_mps2, s.gyro_range_rad_s};
    for (T v : positive) {
      if (!std::isfinite(v) || !(v > T(0))) {
        return false;
      }
    }
    for (T v : non_negative) {
      if (!std::isfinite(v) || !(v >= T(0))) {
        return false;
      }
    }
    settings_ = s;
    period_s_ = T(1) / s.sample_rate_Hz;
    const T omega_c = std::sqrt(T(2)) / s.accel_time_constant_s;  // Butterworth cutoff, rad/s
    lp_stiffness_ = period_s_ * omega_c * omega_c;
    lp_damping_ = period_s_ * std::sqrt(T(2)) * omega_c;
    const T warmup = s.accel_time_constant_s * s.sample_rate_Hz;
    warmup_samples_ = warmup >= T(1e9) ? 1000000000 : static_cast<std::int32_t>(warmup);
    rest_gain_ = period_s_ / (s.rest_filter_time_constant_s + period_s_);
    motion_bias_gain_ = s.motion_bias_time_constant_s > T(0)
                            ? period_s_ / (s.motion_bias_time_constant_s + period_s_)
                            : T(0);
    rest_min_samples_ = static_cast<std::int32_t>(std::fmin(s.rest_min_s * s.sample_rate_Hz, 1e9));
    return true;
  }
  const QuasiInertialSettings<T>& settings() const { return settings_; }

  // Start from orientation q (sensor in earth frame); the bias estimate is kept.
  void reset_to(const Quaternion<T>& q) {
    q_acc_ = q.normalized();
    q_gyr_ = Quaternion<T>::identity();
    restart_estimation();
    status_ = {};
  }
  bool initialise_from_accel(const Vec3& accel) {
    Quaternion<T> q;
    if (!madgwick_detail::orientation_from_accel(accel, q)) {
      return false;
    }
    reset_to(q);
    return true;
  }
  void clear_bias_estimate() { bias_rad_s_.setZero(); }

  // One sample. false when it was skipped (non-finite input).
  bool update_imu(const Vec3& gyro_rad_s, const Vec3& accel) {
    if (!gyro_rad_s.allFinite() || !accel.allFinite() || !std::isfinite(accel.squaredNorm())) {
      if (status_.rejected_samples != UINT32_MAX) {
        ++status_.rejected_samples;
      }
      return false;
    }
    status_.gyro_saturated = at_range(gyro_rad_s, settings_.gyro_range_rad_s);
    status_.accel_saturated = at_range(accel, settings_.accel_range_mps2);
    if (status_.gyro_saturated) {
      count(status_.gyro_saturated_samples);
      restart_estimation();
    }
    const bool accel_present = !status_.accel_saturated && accel.squaredNorm() > T(0);
    if (status_.accel_saturated) {
      count(status_.accel_saturated_samples);
    }
    detect_rest(gyro_rad_s, accel, accel_present);
    const Vec3 omega = gyro_rad_s - bias_rad_s_;
    integrate_gyro(omega);
    if (accel_present) {
      correct_inclination(accel, omega);
    }
    return true;
  }

  // The estimate q = q_acc ⊗ q_gyr (sensor frame in the earth frame, z up).
  Quaternion<T> quaternion() const { return q_acc_ * q_gyr_; }
  const Vec3& bias_estimate_rad_s() const { return bias_rad_s_; }
  const QuasiInertialStatus<T>& status() const { return status_; }

 private:
  static bool at_range(const Vec3& v, T range) {
    return range > T(0) &&
           (std::fabs(v.x()) >= range || std::fabs(v.y()) >= range || std::fabs(v.z()) >= range);
  }
  static void count(std::uint32_t& n) {
    if (n != UINT32_MAX) {
      ++n;
    }
  }
  // q / |q| for a q within ~1e-6 of unit norm (a product of unit quaternions: the strapdown step
  // and the correction are unit by construction) by one Newton step of 1/sqrt, (3 - |q|²) / 2:
  // its error is of the order of (1 - |q|²)², below float resolution; no sqrt, no division.
  static Quaternion<T> normalized_fast(const Quaternion<T>& q) {
    const T inv = (T(3) - q.squared_norm()) * T(0.5);
    return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
  }

  void restart_estimation() {
    lp_count_ = 0;
    lp_rate_.setZero();
    rest_samples_ = 0;
    rest_initialised_ = false;
    status_.rest_detected = false;
  }

  // q_gyr ⊗ (cos(θ/2), sin(θ/2) w/|w|), θ = |w| T, by series to θ⁴ (at 1 kHz and 2000 °/s,
  // θ = 0.035: the next term is below float resolution).
  void integrate_gyro(const Vec3& omega) {
    const T theta2 = omega.squaredNorm() * period_s_ * period_s_;
    const T c = T(1) - theta2 * (T(1) / T(8)) + theta2 * theta2 * (T(1) / T(384));
    const T s =
        T(0.5) * period_s_ * (T(1) - theta2 * (T(1) / T(24)) + theta2 * theta2 * (T(1) / T(1920)));
    const Quaternion<T> step{c, s * omega.x(), s * omega.y(), s * omega.z()};
    q_gyr_ = normalized_fast(q_gyr_ * step);
  }

  // Low-pass of a_I (running mean while warming up), then the full inclination correction of
  // q_acc toward the filtered vector, then the weak in-motion bias update.
  void correct_inclination(const Vec3& accel, const Vec3& omega) {
    const Vec3 a_inertial = q_gyr_.rotate(accel);
    if (lp_count_ < warmup_samples_) {
      ++lp_count_;
      lp_ += (a_inertial - lp_) * (T(1) / static_cast<T>(lp_count_));
    } else {
      lp_rate_ += lp_stiffness_ * (a_inertial - lp_) - lp_damping_ * lp_rate_;
      lp_ += period_s_ * lp_rate_;
    }
    const Vec3 v = q_acc_.rotate(lp_);
    const T n2 = v.squaredNorm();
    if (!(n2 > T(0))) {
      return;
    }
    const Vec3 a_earth = v * (T(1) / std::sqrt(n2));
    // Smallest rotation taking a_earth to +z: axis a x z, half-angle cosine sqrt((1 + a_z) / 2).
    const T w = std::sqrt(std::fmax((T(1) + a_earth.z()) * T(0.5), T(0)));
    Quaternion<T> correction{T(0), T(1), T(0), T(0)};  // a_earth = -z: any horizontal axis
    if (w > T(1e-6)) {
      const T k = T(0.5) / w;
      correction = {w, a_earth.y() * k, -a_earth.x() * k, T(0)};
    }
    q_acc_ = normalized_fast(correction * q_acc_);
    if (motion_bias_gain_ > T(0) && !status_.rest_detected &&
        omega.squaredNorm() < settings_.motion_gate_rad_s * settings_.motion_gate_rad_s) {
      update_bias_in_motion(a_earth);
    }
  }

  // w_c = (a_y, -a_x, 0) / T in E; e = R^T w_c (rows 0 and 1 of R(q)).
  void update_bias_in_motion(const Vec3& a_earth) {
    const Quaternion<T> q = quaternion();
    const T wx = a_earth.y() * settings_.sample_rate_Hz,
            wy = -a_earth.x() * settings_.sample_rate_Hz;
    const Vec3 row0(T(1) - T(2) * (q.y * q.y + q.z * q.z), T(2) * (q.x * q.y - q.w * q.z),
                    T(2) * (q.x * q.z + q.w * q.y));
    const Vec3 row1(T(2) * (q.x * q.y + q.w * q.z), T(1) - T(2) * (q.x * q.x + q.z * q.z),
                    T(2) * (q.y * q.z - q.w * q.x));
    const Vec3 e = wx * row0 + wy * row1;
    const T limit = settings_.bias_limit_rad_s;
    for (int i = 0; i < 3; ++i) {
      const T ei = e[i] > limit ? limit : (e[i] < -limit ? -limit : e[i]);
      bias_rad_s_[i] = clip(bias_rad_s_[i] - motion_bias_gain_ * ei);
    }
  }

  T clip(T b) const {
    const T limit = settings_.bias_limit_rad_s;
    return b > limit ? limit : (b < -limit ? -limit : b);
  }

  // Rest: both sensors close to their own low-passed values for rest_min_s; then b follows the
  // low-passed gyro. Uses the measured gyro (before the bias estimate is removed).
  void detect_rest(const Vec3& gyro, const Vec3& accel, bool accel_present) {
    if (!rest_initialised_) {
      rest_gyro_lp_ = gyro;
      rest_accel_lp_ = accel;
      rest_initialised_ = true;
    }
    rest_gyro_lp_ += rest_gain_ * (gyro - rest_gyro_lp_);
    rest_accel_lp_ += rest_gain_ * (accel - rest_accel_lp_);
    const T limit = settings_.bias_limit_rad_s;
    const bool still = accel_present &&
                       (gyro - rest_gyro_lp_).squaredNorm() <
                           settings_.rest_gyro_rad_s * settings_.rest_gyro_rad_s &&
                       (accel - rest_accel_lp_).squaredNorm() <
                           settings_.rest_accel_mps2 * settings_.rest_accel_mps2 &&
                       std::fabs(rest_gyro_lp_.x()) <= limit &&
                       std::fabs(rest_gyro_lp_.y()) <= limit &&
                       std::fabs(rest_gyro_lp_.z()) <= limit;
    rest_samples_ =
        still ? (rest_samples_ < rest_min_samples_ ? rest_samples_ + 1 : rest_samples_) : 0;
    status_.rest_detected = still && rest_samples_ >= rest_min_samples_;
    if (status_.rest_detected) {
      for (int i = 0; i < 3; ++i) {
        bias_rad_s_[i] = clip(bias_rad_s_[i] + rest_gain_ * (rest_gyro_lp_[i] - bias_rad_s_[i]));
      }
    }
  }

  QuasiInertialSettings<T> settings_{};
  T period_s_{T(0.001)};
  T lp_stiffness_{T(0)};
  T lp_damping_{T(0)};
  T rest_gain_{T(0)};
  T motion_bias_gain_{T(0)};
  std::int32_t warmup_samples_{3000};
  std::int32_t rest_min_samples_{1500};
  Quaternion<T> q_gyr_{};
  Quaternion<T> q_acc_{};
  Vec3 lp_{Vec3::Zero()};
  Vec3 lp_rate_{Vec3::Zero()};
  std::int32_t lp_count_{0};
  Vec3 rest_gyro_lp_{Vec3::Zero()};
  Vec3 rest_accel_lp_{Vec3::Zero()};
  bool rest_initialised_{false};
  std::int32_t rest_samples_{0};
  Vec3 bias_rad_s_{Vec3::Zero()};
  QuasiInertialStatus<T> status_{};
};

using QuasiInertialFilterf = QuasiInertialFilter<float>;

}  // namespace plantar
