// QuasiInertialFixed's member functions (quasi_inertial_fixed.hpp says what and in which formats).
#pragma once

namespace plantar {

inline bool QuasiInertialFixed::configure(const QuasiInertialFixedSettings& s) {
  QuasiInertialFilter<float> check;
  if (!check.configure(s.filter) || !std::isfinite(s.gyro_rad_s_per_unit) ||
      !(s.gyro_rad_s_per_unit > 0.0f) || !std::isfinite(s.accel_mps2_per_unit) ||
      !(s.accel_mps2_per_unit > 0.0f)) {
    return false;
  }
  const QuasiInertialSettings<float>& f = s.filter;
  const double period_s = 1.0 / static_cast<double>(f.sample_rate_Hz);
  const double unit = s.gyro_rad_s_per_unit;
  const double omega_c = std::sqrt(2.0) / static_cast<double>(f.accel_time_constant_s);
  const auto half_angle =
      fixed::ScaledConstant::from(static_cast<float>(unit * period_s * 0.5 * 1073741824.0));
  const auto to_q22 = fixed::ScaledConstant::from(
      static_cast<float>(static_cast<double>(s.accel_mps2_per_unit) / 9.80665 * 4194304.0));
  const auto stiffness = quasi_fixed::Gain16::from(period_s * period_s * omega_c * omega_c * 65536);
  const auto damping = quasi_fixed::Gain16::from(period_s * std::sqrt(2.0) * omega_c);
  const double rest_tau = static_cast<double>(f.rest_filter_time_constant_s);
  const auto rest = quasi_fixed::Gain16::from(period_s / (rest_tau + period_s));
  const double motion_tau = static_cast<double>(f.motion_bias_time_constant_s);
  // k_m e with e = u / (T unit) gyro units, u a Q30 angle per step, into units x 2^16.
  const quasi_fixed::Gain16 motion =
      motion_tau > 0 ? quasi_fixed::Gain16::from(period_s / (motion_tau + period_s) /
                                                 (period_s * unit) * 65536.0 / 1073741824.0)
                     : quasi_fixed::Gain16{};
  const double limit_units = static_cast<double>(f.bias_limit_rad_s) / unit;
  if (half_angle.mantissa == 0 || to_q22.mantissa == 0 || stiffness.mantissa == 0 ||
      damping.mantissa == 0 || rest.mantissa == 0 || (motion_tau > 0 && motion.mantissa == 0) ||
      limit_units * 65536.0 > 4e18) {
    return false;
  }
  settings_ = s;
  half_angle_per_unit_ = half_angle;
  accel_to_q22_ = to_q22;
  lp_stiffness_ = stiffness;
  lp_damping_ = damping;
  rest_gain_ = rest;
  motion_bias_gain_ = motion;
  bias_limit_units_ = std::llround(limit_units);
  bias_limit_q16_ = std::llround(limit_units * 65536.0);
  bias_limit_step_q30_ = static_cast<std::int32_t>(
      std::fmin(static_cast<double>(f.bias_limit_rad_s) * period_s * 1073741824.0, 1e9));
  const double rest_units = static_cast<double>(f.rest_gyro_rad_s) / unit;
  rest_gyro2_ = std::llround(std::fmin(rest_units * rest_units, 4e18));
  const double rest_q22 = static_cast<double>(f.rest_accel_mps2) / 9.80665 * 4194304.0;
  rest_accel2_q44_ = std::llround(std::fmin(rest_q22 * rest_q22, 4e18));
  const double gate_units = static_cast<double>(f.motion_gate_rad_s) / unit;
  gate2_ = std::llround(std::fmin(gate_units * gate_units, 4e18));
  gyro_range_ = std::llround(std::fmin(static_cast<double>(f.gyro_range_rad_s) / unit, 4e18));
  accel_range_ = std::llround(
      std::fmin(static_cast<double>(f.accel_range_mps2 / s.accel_mps2_per_unit), 4e18));
  warmup_samples_ = static_cast<std::int32_t>(
      std::fmin(static_cast<double>(f.accel_time_constant_s) / period_s, 1e9));
  rest_min_samples_ =
      static_cast<std::int32_t>(std::fmin(static_cast<double>(f.rest_min_s) / period_s, 1e9));
  return true;
}

inline void QuasiInertialFixed::update(const std::int32_t (&gyro)[3],
                                       const std::int32_t (&accel)[3]) {
  status_.gyro_saturated = at_range(gyro, gyro_range_);
  status_.accel_saturated = at_range(accel, accel_range_);
  if (status_.gyro_saturated) {
    count(status_.gyro_saturated_samples);
    restart_estimation();
  }
  if (status_.accel_saturated) {
    count(status_.accel_saturated_samples);
  }
  const bool accel_present =
      !status_.accel_saturated && (accel[0] != 0 || accel[1] != 0 || accel[2] != 0);
  std::int32_t a_q22[3] = {0, 0, 0};
  if (accel_present) {
    for (int i = 0; i < 3; ++i) {
      a_q22[i] = static_cast<std::int32_t>(accel_to_q22_.apply(accel[i]));
    }
  }
  detect_rest(gyro, a_q22, accel_present);
  std::int32_t omega[3];
  std::int64_t omega2 = 0;
  for (int i = 0; i < 3; ++i) {
    omega[i] = static_cast<std::int32_t>(gyro[i] - fixed::round_shift(bias_q16_[i], 16));
    omega2 += std::int64_t{omega[i]} * omega[i];
  }
  integrate_gyro(omega);
  if (accel_present) {
    const bool motion_update =
        motion_bias_gain_.mantissa != 0 && !status_.rest_detected && omega2 < gate2_;
    correct_inclination(a_q22, motion_update);
  }
}

// q_gyr ⊗ (1 - |h|²/2, h (1 - |h|²/6)), h = w T / 2 (Q30), then normalised.
inline void QuasiInertialFixed::integrate_gyro(const std::int32_t (&omega)[3]) {
  std::int64_t h[3];
  for (int i = 0; i < 3; ++i) {
    h[i] = half_angle_per_unit_.apply(omega[i]);
  }
  const std::int64_t h2 = fixed::round_shift(h[0] * h[0] + h[1] * h[1] + h[2] * h[2], 30);
  const std::int64_t sin_factor = fixed::kOneQ30 - h2 / 6;
  const std::int32_t step[4] = {
      static_cast<std::int32_t>(fixed::kOneQ30 - h2 / 2), quasi_fixed::q30_mul(h[0], sin_factor),
      quasi_fixed::q30_mul(h[1], sin_factor), quasi_fixed::q30_mul(h[2], sin_factor)};
  std::int32_t next[4];
  quasi_fixed::multiply(q_gyr_, step, next);
  for (int i = 0; i < 4; ++i) {
    q_gyr_[i] = next[i];
  }
}

inline void QuasiInertialFixed::correct_inclination(const std::int32_t (&a_q22)[3],
                                                    bool motion_update) {
  std::int32_t a_inertial[3];
  quasi_fixed::rotate(q_gyr_, a_q22, a_inertial);
  if (lp_count_ < warmup_samples_) {
    ++lp_count_;
    for (int i = 0; i < 3; ++i) {
      lp_q38_[i] += ((std::int64_t{a_inertial[i]} << 16) - lp_q38_[i]) / lp_count_;
    }
  } else {
    for (int i = 0; i < 3; ++i) {
      const std::int64_t diff_q22 = a_inertial[i] - fixed::round_shift(lp_q38_[i], 16);
      lp_rate_q38_[i] += lp_stiffness_.apply(diff_q22) - lp_damping_.apply(lp_rate_q38_[i]);
      lp_q38_[i] += lp_rate_q38_[i];
    }
  }
  const std::int32_t lp_q22[3] = {static_cast<std::int32_t>(fixed::round_shift(lp_q38_[0], 16)),
                                  static_cast<std::int32_t>(fixed::round_shift(lp_q38_[1], 16)),
                                  static_cast<std::int32_t>(fixed::round_shift(lp_q38_[2], 16))};
  std::int32_t v[3], a_earth[3];
  quasi_fixed::rotate(q_acc_, lp_q22, v);
  if (!fixed::normalize_q30(v, a_earth)) {
    return;
  }
  // cos(half angle) = sqrt(s), s = (1 + a_z) / 2; the vector part is (a_y, -a_x, 0) / (2 sqrt(s)).
  const std::int64_t s = (std::int64_t{fixed::kOneQ30} + a_earth[2]) >> 1;
  std::int32_t correction[4] = {0, fixed::kOneQ30, 0, 0};  // a_earth = -z: any horizontal axis
  if (s > (std::int64_t{1} << 8)) {                        // cos(half angle) > 2^-11
    const fixed::Rsqrt r = fixed::rsqrt(static_cast<std::uint64_t>(s));
    // 1/sqrt(s) in Q30 = y 2^(15 - e/2).
    const std::int64_t inv_sqrt_q30 = std::int64_t{r.y_q30} << (15 - r.half_exponent);
    correction[0] = static_cast<std::int32_t>(fixed::round_shift(s * inv_sqrt_q30, 30));
    correction[1] = static_cast<std::int32_t>(fixed::round_shift(a_earth[1] * inv_sqrt_q30, 31));
    correction[2] = static_cast<std::int32_t>(-fixed::round_shift(a_earth[0] * inv_sqrt_q30, 31));
    correction[3] = 0;
  }
  std::int32_t next[4];
  quasi_fixed::multiply(correction, q_acc_, next);
  for (int i = 0; i < 4; ++i) {
    q_acc_[i] = next[i];
  }
  if (motion_update) {
    update_bias_in_motion(a_earth);
  }
}

// u = T R^T w_c = a_y row0 - a_x row1 (Q30 angle per step), clipped; b -= k_m u / (T unit).
inline void QuasiInertialFixed::update_bias_in_motion(const std::int32_t (&a_earth)[3]) {
  std::int32_t q[4];
  quasi_fixed::multiply_raw(q_acc_, q_gyr_, q);
  const std::int64_t w = q[0], x = q[1], y = q[2], z = q[3];
  const std::int64_t one = fixed::kOneQ30;
  const std::int64_t row0[3] = {one - 2 * fixed::round_shift(y * y + z * z, 30),
                                2 * fixed::round_shift(x * y - w * z, 30),
                                2 * fixed::round_shift(x * z + w * y, 30)};
  const std::int64_t row1[3] = {2 * fixed::round_shift(x * y + w * z, 30),
                                one - 2 * fixed::round_shift(x * x + z * z, 30),
                                2 * fixed::round_shift(y * z - w * x, 30)};
  const std::int64_t limit = bias_limit_step_q30_;
  for (int i = 0; i < 3; ++i) {
    std::int64_t u = fixed::round_shift(a_earth[1] * row0[i] - a_earth[0] * row1[i], 30);
    u = u > limit ? limit : (u < -limit ? -limit : u);
    bias_q16_[i] = clip_bias(bias_q16_[i] - motion_bias_gain_.apply(u));
  }
}

inline void QuasiInertialFixed::detect_rest(const std::int32_t (&gyro)[3],
                                            const std::int32_t (&a_q22)[3], bool accel_present) {
  if (!rest_initialised_) {
    for (int i = 0; i < 3; ++i) {
      rest_gyro_q8_[i] = std::int64_t{gyro[i]} << 8;
      rest_accel_q30_[i] = std::int64_t{a_q22[i]} << 8;
    }
    rest_initialised_ = true;
  }
  std::int64_t gyro_dev2 = 0, accel_dev2 = 0;
  bool within_limit = true;
  for (int i = 0; i < 3; ++i) {
    rest_gyro_q8_[i] += rest_gain_.apply((std::int64_t{gyro[i]} << 8) - rest_gyro_q8_[i]);
    rest_accel_q30_[i] += rest_gain_.apply((std::int64_t{a_q22[i]} << 8) - rest_accel_q30_[i]);
    const std::int64_t g_lp = fixed::round_shift(rest_gyro_q8_[i], 8);
    const std::int64_t dg = gyro[i] - g_lp;
    const std::int64_t da = a_q22[i] - fixed::round_shift(rest_accel_q30_[i], 8);
    gyro_dev2 += dg * dg;
    accel_dev2 += da * da;
    within_limit = within_limit && g_lp <= bias_limit_units_ && -g_lp <= bias_limit_units_;
  }
  const bool still =
      accel_present && gyro_dev2 < rest_gyro2_ && accel_dev2 < rest_accel2_q44_ && within_limit;
  rest_samples_ =
      still ? (rest_samples_ < rest_min_samples_ ? rest_samples_ + 1 : rest_samples_) : 0;
  status_.rest_detected = still && rest_samples_ >= rest_min_samples_;
  if (status_.rest_detected) {
    for (int i = 0; i < 3; ++i) {
      bias_q16_[i] =
          clip_bias(bias_q16_[i] + rest_gain_.apply((rest_gyro_q8_[i] << 8) - bias_q16_[i]));
    }
  }
}

}  // namespace plantar
