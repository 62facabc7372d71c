// The quasi-inertial filter (quasi_inertial_filter.hpp: the equations, their source and why) in
// integer arithmetic, for MCUs without an FPU (the Cortex-M3 IMU board, where the float filter
// costs ~16 000 soft-float instructions per update). Same settings, same steps, same order:
// strapdown (series to second order in the half angle), the accelerometer rotated into the
// almost-inertial frame and low-passed there (start-up running mean, then the second-order
// filter), the full inclination correction of q_acc, rest detection, the bias at rest and the
// gated in-motion bias update.
//
// Formats: quaternions and unit vectors Q30 (int32); the accelerometer is converted once per
// sample to Q22 in units of g (|a| < 16 g fits an int32 with room for rotation); the low-pass
// state Q38 (Q22 + 16 fraction bits, int64); the bias in gyro units x 2^16 (int64); rest
// low-passes x 2^8. Filter gains are 16-bit mantissas (Gain16: x * m >> shift, exact for
// |x| < 2^47), set at configure(); update() does no floating point and one division only while
// the start-up mean runs. Inputs: gyro as integers of gyro_rad_s_per_unit (the board: bias-
// corrected counts x 256), accelerometer as integers of accel_mps2_per_unit (the board: counts);
// an all-zero accelerometer means "no accelerometer".
#pragma once

#include <cmath>
#include <cstdint>

#include "plantar/common/fixed_point.hpp"
#include "plantar/common/quasi_inertial_filter.hpp"
#include "plantar/common/quaternion.hpp"

namespace plantar {

struct QuasiInertialFixedSettings {
  QuasiInertialSettings<float> filter{};  // the float filter's settings, same meaning
  float gyro_rad_s_per_unit = 1.0f;
  float accel_mps2_per_unit = 1.0f;
};

namespace quasi_fixed {

// A positive gain as m * 2^-shift, m in [2^15, 2^16]: fixed::ScaledConstant's 31-bit mantissa
// rounded to 16 bits, so that x * m cannot overflow for |x| < 2^47.
struct Gain16 {
  std::int64_t mantissa = 0;
  int shift = 1;
  static Gain16 from(double value) {
    const fixed::ScaledConstant c = fixed::ScaledConstant::from(static_cast<float>(value));
    if (c.mantissa == 0 || c.shift <= 16) {
      return {};
    }
    return {(std::int64_t{c.mantissa} + (1 << 14)) >> 15, c.shift - 15};
  }
  constexpr std::int64_t apply(std::int64_t x) const {
    return mantissa == 0 ? 0 : fixed::mul_shift(x, mantissa, shift);
  }
};

constexpr std::int32_t q30_mul(std::int64_t a, std::int64_t b) {
  return static_cast<std::int32_t>(fixed::round_shift(a * b, 30));
}

// a ⊗ b in Q30, not normalised (a product of unit quaternions is unit up to rounding).
inline void multiply_raw(const std::int32_t (&a)[4], const std::int32_t (&b)[4],
                         std::int32_t (&out)[4]) {
  const std::int64_t a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
  const std::int64_t b0 = b[0], b1 = b[1], b2 = b[2], b3 = b[3];
  out[0] = static_cast<std::int32_t>(fixed::round_shift(a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, 30));
  out[1] = static_cast<std::int32_t>(fixed::round_shift(a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2, 30));
  out[2] = static_cast<std::int32_t>(fixed::round_shift(a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, 30));
  out[3] = static_cast<std::int32_t>(fixed::round_shift(a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0, 30));
}

// a ⊗ b in Q30, normalised.
inline void multiply(const std::int32_t (&a)[4], const std::int32_t (&b)[4],
                     std::int32_t (&out)[4]) {
  std::int32_t r[4];
  multiply_raw(a, b, r);
  if (!fixed::normalize_q30(r, out)) {  // only a zero product (never for unit inputs)
    out[0] = fixed::kOneQ30;
    out[1] = out[2] = out[3] = 0;
  }
}

// v' = v + 2w (u x v) + 2 u x (u x v) for a Q30 unit quaternion; v in any format, |v_i| < 2^28.
inline void rotate(const std::int32_t (&q)[4], const std::int32_t (&v)[3], std::int32_t (&out)[3]) {
  const std::int64_t w = q[0], x = q[1], y = q[2], z = q[3];
  const std::int64_t t0 = 2 * fixed::round_shift(y * v[2] - z * v[1], 30);
  const std::int64_t t1 = 2 * fixed::round_shift(z * v[0] - x * v[2], 30);
  const std::int64_t t2 = 2 * fixed::round_shift(x * v[1] - y * v[0], 30);
  out[0] = static_cast<std::int32_t>(v[0] + fixed::round_shift(w * t0 + y * t2 - z * t1, 30));
  out[1] = static_cast<std::int32_t>(v[1] + fixed::round_shift(w * t1 + z * t0 - x * t2, 30));
  out[2] = static_cast<std::int32_t>(v[2] + fixed::round_shift(w * t2 + x * t1 - y * t0, 30));
}

}  // namespace quasi_fixed

class QuasiInertialFixed {
 public:
  QuasiInertialFixed() { configure(QuasiInertialFixedSettings{}); }

  // false (old settings kept) when the float filter would refuse the settings, a unit is not
  // positive, or a constant does not fit its format.
  bool configure(const QuasiInertialFixedSettings& s);
  const QuasiInertialFixedSettings& settings() const { return settings_; }

  void reset_to(const Quaternion<float>& q) {
    const Quaternion<float> n = q.normalized();
    q_acc_[0] = fixed::to_q30(static_cast<double>(n.w));
    q_acc_[1] = fixed::to_q30(static_cast<double>(n.x));
    q_acc_[2] = fixed::to_q30(static_cast<double>(n.y));
    q_acc_[3] = fixed::to_q30(static_cast<double>(n.z));
    q_gyr_[0] = fixed::kOneQ30;
    q_gyr_[1] = q_gyr_[2] = q_gyr_[3] = 0;
    restart_estimation();
    status_ = {};
  }
  void clear_bias_estimate() { bias_q16_[0] = bias_q16_[1] = bias_q16_[2] = 0; }

  void update(const std::int32_t (&gyro)[3], const std::int32_t (&accel)[3]);

  // q_acc ⊗ q_gyr, Q30.
  void q30(std::int32_t (&q)[4]) const { quasi_fixed::multiply(q_acc_, q_gyr_, q); }
  Quaternion<float> quaternion() const {
    std::int32_t q[4];
    q30(q);
    return {fixed::q30_to_float(q[0]), fixed::q30_to_float(q[1]), fixed::q30_to_float(q[2]),
            fixed::q30_to_float(q[3])};
  }
  // The bias estimate in gyro units.
  float bias_estimate(int axis) const {
    return static_cast<float>(bias_q16_[axis]) * (1.0f / 65536.0f);
  }
  const QuasiInertialStatus<float>& status() const { return status_; }

 private:
  static bool at_range(const std::int32_t (&v)[3], std::int64_t range) {
    return range > 0 && (std::int64_t{v[0]} >= range || -std::int64_t{v[0]} >= range ||
                         std::int64_t{v[1]} >= range || -std::int64_t{v[1]} >= range ||
                         std::int64_t{v[2]} >= range || -std::int64_t{v[2]} >= range);
  }
  static void count(std::uint32_t& n) {
    if (n != UINT32_MAX) {
      ++n;
    }
  }
  void restart_estimation() {
    lp_count_ = 0;
    lp_rate_q38_[0] = lp_rate_q38_[1] = lp_rate_q38_[2] = 0;
    rest_samples_ = 0;
    rest_initialised_ = false;
    status_.rest_detected = false;
  }
  void integrate_gyro(const std::int32_t (&omega)[3]);
  void correct_inclination(const std::int32_t (&a_q22)[3], bool motion_update);
  void update_bias_in_motion(const std::int32_t (&a_earth)[3]);
  void detect_rest(const std::int32_t (&gyro)[3], const std::int32_t (&a_q22)[3],
                   bool accel_present);
  std::int64_t clip_bias(std::int64_t b) const {
    return b > bias_limit_q16_ ? bias_limit_q16_ : (b < -bias_limit_q16_ ? -bias_limit_q16_ : b);
  }

  QuasiInertialFixedSettings settings_{};
  fixed::ScaledConstant half_angle_per_unit_{};  // w T / 2 in Q30 per gyro unit
  fixed::ScaledConstant accel_to_q22_{};         // accel unit -> Q22 of g
  quasi_fixed::Gain16 lp_stiffness_{};           // T² w_c², Q22 difference -> Q38 rate
  quasi_fixed::Gain16 lp_damping_{};             // T sqrt(2) w_c
  quasi_fixed::Gain16 rest_gain_{};
  quasi_fixed::Gain16 motion_bias_gain_{};  // Q30 angle per step -> gyro units x 2^16, x k_m
  std::int64_t bias_limit_q16_ = 0;         // gyro units x 2^16
  std::int64_t bias_limit_units_ = 0;
  std::int32_t bias_limit_step_q30_ = 0;  // bias_limit T, Q30 angle per step
  std::int64_t rest_gyro2_ = 0;           // units²
  std::int64_t rest_accel2_q44_ = 0;      // (Q22)²
  std::int64_t gate2_ = 0;                // units²
  std::int64_t gyro_range_ = 0;
  std::int64_t accel_range_ = 0;
  std::int32_t warmup_samples_ = 3000;
  std::int32_t rest_min_samples_ = 1500;
  std::int32_t q_gyr_[4] = {fixed::kOneQ30, 0, 0, 0};
  std::int32_t q_acc_[4] = {fixed::kOneQ30, 0, 0, 0};
  std::int64_t lp_q38_[3] = {};
  std::int64_t lp_rate_q38_[3] = {};
  std::int32_t lp_count_ = 0;
  std::int64_t rest_gyro_q8_[3] = {};
  std::int64_t rest_accel_q30_[3] = {};
  bool rest_initialised_ = false;
  std::int32_t rest_samples_ = 0;
  std::int64_t bias_q16_[3] = {};
  QuasiInertialStatus<float> status_{};
};

}  // namespace plantar

#include "plantar/common/quasi_inertial_fixed_impl.hpp"
