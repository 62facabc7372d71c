// Madgwick gradient-descent orientation filter, 6-axis (gyro + accel) and 9-axis (+ magnetometer).
//
// The 6-axis update is DESIGN.md §5 (x-io's original updateIMU) equation for equation, with an
// exact 1/sqrt. The 9-axis update is Madgwick's report (eq. 25-34 / x-io's update) with the field
// reference b = [bx, 0, bz] as in the report: x-io's C code computes `_2bx = sqrt(hx²+hy²)`, which
// is bx, not 2 bx, so its predicted field is half the measured one; here `two_bx = 2 bx`.
//
// q is the orientation of the sensor frame S in the earth frame E (quaternion.hpp convention):
// v_E = q ⊗ v_S ⊗ q*. Gyro in rad/s (sensor frame). The accelerometer measures the specific
// force, +g along earth z (up) at rest; units do not matter (it is normalised), nor do they for
// the magnetometer.
//
// Deviations from the reference, each only where the reference would produce NaN:
//   - a zero gradient (the estimate already matches the measurement exactly) skips the feedback
//     step instead of dividing 0 by 0;
//   - an accelerometer vector whose squared norm is 0 or overflows counts as absent / rejected;
//   - a non-finite input, or a non-finite result, rejects the whole sample: the state is left
//     untouched and the status says so.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "plantar/common/quaternion.hpp"

namespace plantar {

// The update's building blocks (quasi_inertial_filter.hpp uses one). Always inlined, as they were
// when they were member functions: the compiled update stays what it was (144 instructions on the
// M4F), and both of Madgwick's update paths keep rounding alike under FMA contraction.
namespace madgwick_detail {

// qDot = 0.5 q ⊗ (0, g).
template <typename T>
[[gnu::always_inline]] inline Quaternion<T> gyro_rate(const Quaternion<T>& q,
                                                      const Eigen::Matrix<T, 3, 1>& g) {
  const T q0 = q.w, q1 = q.x, q2 = q.y, q3 = q.z;
  return {T(0.5) * (-q1 * g.x() - q2 * g.y() - q3 * g.z()),
          T(0.5) * (q0 * g.x() + q2 * g.z() - q3 * g.y()),
          T(0.5) * (q0 * g.y() - q1 * g.z() + q3 * g.x()),
          T(0.5) * (q0 * g.z() + q1 * g.y() - q2 * g.x())};
}

// DESIGN.md §5, s = J_g^T f_g for unit a.
template <typename T>
[[gnu::always_inline]] inline Quaternion<T> gradient_imu(const Quaternion<T>& q,
                                                         const Eigen::Matrix<T, 3, 1>& a) {
  const T q0 = q.w, q1 = q.x, q2 = q.y, q3 = q.z;
  const T ax = a.x(), ay = a.y(), az = a.z();
  const T q0q0 = q0 * q0, q1q1 = q1 * q1, q2q2 = q2 * q2, q3q3 = q3 * q3;
  return {T(4) * q0 * q2q2 + T(2) * q2 * ax + T(4) * q0 * q1q1 - T(2) * q1 * ay,
          T(4) * q1 * q3q3 - T(2) * q3 * ax + T(4) * q0q0 * q1 - T(2) * q0 * ay - T(4) * q1 +
              T(8) * q1 * q1q1 + T(8) * q1 * q2q2 + T(4) * q1 * az,
          T(4) * q0q0 * q2 + T(2) * q0 * ax + T(4) * q2 * q3q3 - T(2) * q3 * ay - T(4) * q2 +
              T(8) * q2 * q1q1 + T(8) * q2 * q2q2 + T(4) * q2 * az,
          T(4) * q1q1 * q3 - T(2) * q1 * ax + T(4) * q2q2 * q3 - T(2) * q2 * ay};
}

// Roll and pitch from one accelerometer sample (yaw 0): the sensor-to-earth rotation with
// R^T e_z = a/|a|, roll = atan2(ay, az), pitch = atan2(-ax, sqrt(ay²+az²)), composed as
// qy(pitch) ⊗ qx(roll). false (q untouched) for a zero or non-finite sample.
template <typename T>
bool orientation_from_accel(const Eigen::Matrix<T, 3, 1>& accel, Quaternion<T>& q) {
  const T n2 = accel.squaredNorm();
  if (!std::isfinite(n2) || !(n2 > T(0))) {
    return false;
  }
  const T roll = std::atan2(accel.y(), accel.z());
  const T pitch = std::atan2(-accel.x(), std::sqrt(accel.y() * accel.y() + accel.z() * accel.z()));
  const Quaternion<T> qx{std::cos(roll / T(2)), std::sin(roll / T(2)), T(0), T(0)};
  const Quaternion<T> qy{std::cos(pitch / T(2)), T(0), std::sin(pitch / T(2)), T(0)};
  q = qy * qx;
  return true;
}

}  // namespace madgwick_detail

template <typename T>
struct MadgwickSettings {
  T beta{T(0.1)};            // gradient step gain [rad/s]; 0 = pure gyro integration
  T sample_rate_Hz{T(100)};  // update rate; each update integrates over 1/sample_rate_Hz
};

enum class MadgwickRejection : std::uint8_t {
  kNone = 0,
  kNonFiniteInput = 1,   // NaN/Inf in gyro, accel or magnetometer
  kNonFiniteResult = 2,  // finite input that overflowed (e.g. |a|² or the step)
};

template <typename T>
struct MadgwickStatus {
  bool initialised{false};           // orientation set by reset_to / initialise_from_accel, or
                                     // at least one sample accepted since construction/reset
  bool last_sample_rejected{false};  // the latest update left the state untouched
  MadgwickRejection last_rejection{MadgwickRejection::kNone};
  std::uint32_t rejected_samples{0};  // since construction or reset (saturates)
  T quaternion_norm{1};               // |q| of the stored estimate (1 up to rounding)
};

template <typename T>
class Madgwick {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  Madgwick() { configure(MadgwickSettings<T>{}); }
  // Invalid settings leave the defaults in place (a constructor cannot report): call
  // configure() where the settings come from outside and check its result.
  explicit Madgwick(const MadgwickSettings<T>& settings) {
    if (!configure(settings)) {
      configure(MadgwickSettings<T>{});
    }
  }

  // Rejects (returns false, keeps the old settings) a negative/non-finite beta or a non-positive
  // /non-finite rate.
  bool configure(const MadgwickSettings<T>& s) {
    const bool ok = std::isfinite(s.beta) && s.beta >= T(0) && std::isfinite(s.sample_rate_Hz) &&
                    s.sample_rate_Hz > T(0);
    if (!ok) {
      return false;
    }
    settings_ = s;
    sample_period_s_ = T(1) / s.sample_rate_Hz;
    return true;
  }

  const MadgwickSettings<T>& settings() const { return settings_; }

  // Back to identity, not initialised, counters cleared.
  void reset() {
    q_ = Quaternion<T>::identity();
    initialised_ = false;
    clear_rejections();
  }

  // Start from a known orientation (normalised; a zero/non-finite q gives identity).
  void reset_to(const Quaternion<T>& q) {
    q_ = q.normalized();
    initialised_ = true;
    clear_rejections();
  }

  // Roll and pitch from one accelerometer sample (yaw 0), so the filter need not converge from
  // identity. Returns false (state untouched) when the sample is zero or non-finite.
  bool initialise_from_accel(const Vec3& accel) {
    Quaternion<T> q;
    if (!madgwick_detail::orientation_from_accel(accel, q)) {
      return false;
    }
    reset_to(q);
    return true;
  }

  // 6-axis update. Returns true when the sample was used.
  bool update_imu(const Vec3& gyro_rad_s, const Vec3& accel) {
    if (!all_finite(gyro_rad_s) || !all_finite(accel)) {
      return reject(MadgwickRejection::kNonFiniteInput);
    }
    Quaternion<T> q_dot = gyro_rate(gyro_rad_s);
    const T a2 = accel.squaredNorm();
    if (!std::isfinite(a2)) {
      return reject(MadgwickRejection::kNonFiniteResult);
    }
    if (a2 > T(0)) {
      const Vec3 a = accel * (T(1) / std::sqrt(a2));
      subtract_step(q_dot, gradient_imu(a));
    }
    return integrate(q_dot);
  }

  // 9-axis update. A zero magnetometer falls back to update_imu (as the reference does); a zero
  // accelerometer skips all feedback (gyro only).
  bool update_marg(const Vec3& gyro_rad_s, const Vec3& accel, const Vec3& mag) {
    if (!all_finite(gyro_rad_s) || !all_finite(accel) || !all_finite(mag)) {
      return reject(MadgwickRejection::kNonFiniteInput);
    }
    const T m2 = mag.squaredNorm();
    if (!std::isfinite(m2)) {
      return reject(MadgwickRejection::kNonFiniteResult);
    }
    if (!(m2 > T(0))) {
      return update_imu(gyro_rad_s, accel);
    }
    Quaternion<T> q_dot = gyro_rate(gyro_rad_s);
    const T a2 = accel.squaredNorm();
    if (!std::isfinite(a2)) {
      return reject(MadgwickRejection::kNonFiniteResult);
    }
    if (a2 > T(0)) {
      const Vec3 a = accel * (T(1) / std::sqrt(a2));
      const Vec3 m = mag * (T(1) / std::sqrt(m2));
      subtract_step(q_dot, gradient_marg(a, m));
    }
    return integrate(q_dot);
  }

  const Quaternion<T>& quaternion() const { return q_; }

  MadgwickStatus<T> status() const {
    MadgwickStatus<T> s;
    s.initialised = initialised_;
    s.last_sample_rejected = last_rejection_ != MadgwickRejection::kNone;
    s.last_rejection = last_rejection_;
    s.rejected_samples = rejected_samples_;
    s.quaternion_norm = q_.norm();
    return s;
  }

 private:
  static bool all_finite(const Vec3& v) {
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
  }

  Quaternion<T> gyro_rate(const Vec3& g) const { return madgwick_detail::gyro_rate(q_, g); }
  Quaternion<T> gradient_imu(const Vec3& a) const { return madgwick_detail::gradient_imu(q_, a); }

  // Madgwick's report: s = J_g^T f_g + J_b^T f_b with the earth field b = [bx, 0, bz] rebuilt
  // each step from h = q ⊗ m ⊗ q*, for unit a and m.
  Quaternion<T> gradient_marg(const Vec3& a, const Vec3& m) const {
    const T q0 = q_.w, q1 = q_.x, q2 = q_.y, q3 = q_.z;
    const T ax = a.x(), ay = a.y(), az = a.z();
    const T mx = m.x(), my = m.y(), mz = m.z();
    const T q0q0 = q0 * q0, q0q1 = q0 * q1, q0q2 = q0 * q2, q0q3 = q0 * q3;
    const T q1q1 = q1 * q1, q1q2 = q1 * q2, q1q3 = q1 * q3;
    const T q2q2 = q2 * q2, q2q3 = q2 * q3, q3q3 = q3 * q3;
    const T two_q0 = T(2) * q0, two_q1 = T(2) * q1, two_q2 = T(2) * q2, two_q3 = T(2) * q3;
    // h = q ⊗ (0, m) ⊗ q* (the measured field in the earth frame).
    const T hx =
        mx * (q0q0 + q1q1 - q2q2 - q3q3) + T(2) * my * (q1q2 - q0q3) + T(2) * mz * (q1q3 + q0q2);
    const T hy =
        T(2) * mx * (q1q2 + q0q3) + my * (q0q0 - q1q1 + q2q2 - q3q3) + T(2) * mz * (q2q3 - q0q1);
    const T hz =
        T(2) * mx * (q1q3 - q0q2) + T(2) * my * (q2q3 + q0q1) + mz * (q0q0 - q1q1 - q2q2 + q3q3);
    const T two_bx = T(2) * std::sqrt(hx * hx + hy * hy);
    const T two_bz = T(2) * hz;
    const T four_bx = T(2) * two_bx, four_bz = T(2) * two_bz;
    // Objective components f (gravity then field), as in the report.
    const T fg1 = T(2) * (q1q3 - q0q2) - ax;
    const T fg2 = T(2) * (q0q1 + q2q3) - ay;
    const T fg3 = T(2) * (T(0.5) - q1q1 - q2q2) - az;
    const T fb1 = two_bx * (T(0.5) - q2q2 - q3q3) + two_bz * (q1q3 - q0q2) - mx;
    const T fb2 = two_bx * (q1q2 - q0q3) + two_bz * (q0q1 + q2q3) - my;
    const T fb3 = two_bx * (q0q2 + q1q3) + two_bz * (T(0.5) - q1q1 - q2q2) - mz;
    return {-two_q2 * fg1 + two_q1 * fg2 - two_bz * q2 * fb1 + (-two_bx * q3 + two_bz * q1) * fb2 +
                two_bx * q2 * fb3,
            two_q3 * fg1 + two_q0 * fg2 - T(4) * q1 * fg3 + two_bz * q3 * fb1 +
                (two_bx * q2 + two_bz * q0) * fb2 + (two_bx * q3 - four_bz * q1) * fb3,
            -two_q0 * fg1 + two_q3 * fg2 - T(4) * q2 * fg3 + (-four_bx * q2 - two_bz * q0) * fb1 +
                (two_bx * q1 + two_bz * q3) * fb2 + (two_bx * q0 - four_bz * q2) * fb3,
            two_q1 * fg1 + two_q2 * fg2 + (-four_bx * q3 + two_bz * q1) * fb1 +
                (-two_bx * q0 + two_bz * q2) * fb2 + two_bx * q1 * fb3};
  }

  // s /= |s|; qDot -= β s. A zero gradient means no correction is needed.
  void subtract_step(Quaternion<T>& q_dot, const Quaternion<T>& s) const {
    const T s2 = s.squared_norm();
    if (!(s2 > T(0)) || !std::isfinite(s2)) {
      return;
    }
    const T k = settings_.beta / std::sqrt(s2);
    q_dot.w -= k * s.w;
    q_dot.x -= k * s.x;
    q_dot.y -= k * s.y;
    q_dot.z -= k * s.z;
  }

  // q += qDot / fs; q /= |q|; the state only changes if the result is finite.
  bool integrate(const Quaternion<T>& q_dot) {
    const Quaternion<T> q{q_.w + q_dot.w * sample_period_s_, q_.x + q_dot.x * sample_period_s_,
                          q_.y + q_dot.y * sample_period_s_, q_.z + q_dot.z * sample_period_s_};
    const T n2 = q.squared_norm();
    if (!std::isfinite(n2) || !(n2 > T(0))) {
      return reject(MadgwickRejection::kNonFiniteResult);
    }
    const T inv_norm = T(1) / std::sqrt(n2);
    q_ = {q.w * inv_norm, q.x * inv_norm, q.y * inv_norm, q.z * inv_norm};
    initialised_ = true;
    last_rejection_ = MadgwickRejection::kNone;
    return true;
  }

  bool reject(MadgwickRejection why) {
    last_rejection_ = why;
    if (rejected_samples_ != UINT32_MAX) {
      ++rejected_samples_;
    }
    return false;
  }

  void clear_rejections() {
    last_rejection_ = MadgwickRejection::kNone;
    rejected_samples_ = 0;
  }

  MadgwickSettings<T> settings_{};
  T sample_period_s_{T(0.01)};
  Quaternion<T> q_{};
  bool initialised_{false};
  MadgwickRejection last_rejection_{MadgwickRejection::kNone};
  std::uint32_t rejected_samples_{0};
};

using Madgwickf = Madgwick<float>;
using Madgwickd = Madgwick<double>;

}  // namespace plantar
