#include "plantar/imu_board/acquisition.hpp"

#include <cmath>
#include <cstring>

namespace plantar::imu_board {
namespace {

constexpr float kDegToRad = 0.017453292519943295f;

Mpu9250Settings chip_settings(const ImuBoardConfig& c) {
  Mpu9250Settings s;
  s.gyro_fs_sel = static_cast<std::uint8_t>(c.gyro_range);
  s.accel_fs_sel = static_cast<std::uint8_t>(c.accel_range);
  s.gyro_dlpf_cfg = static_cast<std::uint8_t>(c.gyro_dlpf_cfg);
  s.accel_dlpf_cfg = static_cast<std::uint8_t>(c.accel_dlpf_cfg);
  s.sample_rate_div = sample_rate_div_for(static_cast<std::uint32_t>(c.sample_rate_Hz));
  return s;
}

bool same_chip_settings(const Mpu9250Settings& a, const Mpu9250Settings& b) {
  return a.gyro_fs_sel == b.gyro_fs_sel && a.accel_fs_sel == b.accel_fs_sel &&
         a.gyro_dlpf_cfg == b.gyro_dlpf_cfg && a.accel_dlpf_cfg == b.accel_dlpf_cfg &&
         a.sample_rate_div == b.sample_rate_div;
}

std::int64_t squared_counts(float counts) {
  const float c2 = counts * counts;
  return c2 >= 9.0e18f ? INT64_MAX : static_cast<std::int64_t>(c2);
}

bool is_limit(std::int16_t v) {
  return v == INT16_MAX || v == INT16_MIN;
}

// The chip no longer drives MISO: the burst is all pull-up (0xFF) or all 0x00.
bool idle_bus(const BurstData& d) {
  bool all_ff = true, all_zero = true;
  for (std::uint8_t b : d) {
    all_ff = all_ff && b == 0xFFu;
    all_zero = all_zero && b == 0x00u;
  }
  return all_ff || all_zero;
}

}  // namespace

// The saturation ranges stay 0 (unchecked) here: the board flags saturation on the raw counts
// before the filter (sample(), filter_input()).
QuasiInertialSettings<float> robust_settings(const ImuBoardConfig& config) {
  QuasiInertialSettings<float> robust;
  robust.sample_rate_Hz = static_cast<float>(config.sample_rate_Hz);
  robust.accel_time_constant_s = config.accel_tau_s;
  robust.bias_limit_rad_s = config.bias_limit_dps * kDegToRad;
  robust.rest_gyro_rad_s = config.rest_gyro_dps * kDegToRad;
  robust.rest_accel_mps2 = config.rest_accel_mps2;
  robust.rest_min_s = config.rest_min_s;
  robust.motion_bias_time_constant_s = config.motion_bias_tau_s;
  robust.motion_gate_rad_s = config.motion_gate_dps * kDegToRad;
  return robust;
}

bool Acquisition::start(const ImuBoardConfig& config) {
  if (!valid(config)) {
    return false;
  }
  config_ = config;
  derive_settings();
  cycles_ = 0;
  spi_errors_ = 0;
  for (std::uint8_t k = 0; k < kImuCount; ++k) {
    channels_[k] = Channel{};
    configure_filters(channels_[k]);
    if ((config_.enabled_mask >> k) & 1) {
      bring_up(k);
    } else {
      channels_[k].reading.status = ImuStatus::kDisabled;
    }
  }
  return true;
}

bool Acquisition::apply(const ImuBoardConfig& config) {
  if (!valid(config)) {
    return false;
  }
  const Mpu9250Settings old_chip = chip_;
  const ImuScale old_scale = scale_;
  const FilterMode old_mode = config_.filter_mode;
  std::array<Quaternionf, kImuCount> orientation;
  for (std::size_t k = 0; k < kImuCount; ++k) {
    orientation[k] = quaternion(k);
  }
  config_ = config;
  derive_settings();
  const bool rechip = !same_chip_settings(old_chip, chip_);
  const float bias_ratio = old_scale.gyro_rad_s_per_lsb / scale_.gyro_rad_s_per_lsb;
  for (std::uint8_t k = 0; k < kImuCount; ++k) {
    Channel& c = channels_[k];
    configure_filters(c);
    if (config_.filter_mode != old_mode) {
      c.madgwick.reset_to(orientation[k]);
      c.robust.reset_to(orientation[k]);
      c.robust_fixed.reset_to(orientation[k]);
      c.fixed.reset_to(orientation[k]);
    }
    const bool enabled = (config_.enabled_mask >> k) & 1;
    if (!enabled) {
      c.state = ChannelState::kDisabled;
      c.reading.status = ImuStatus::kDisabled;
      continue;
    }
    if (c.state == ChannelState::kDisabled) {
      bring_up(k);
      continue;
    }
    const bool answering =
        c.state == ChannelState::kCalibrating || c.state == ChannelState::kRunning;
    if (rechip && answering) {
      for (std::int32_t& b : c.bias_q8) {
        b = static_cast<std::int32_t>(std::lround(static_cast<float>(b) * bias_ratio));
      }
      c.window = {};
      if (!Mpu9250Driver::configure(*spi_, k, chip_)) {
        mark_absent(c, ImuStatus::kAbsent);
      }
    }
  }
  return true;
}

void Acquisition::derive_settings() {
  chip_ = chip_settings(config_);
  scale_ = scale_for(chip_);
  const auto rate = static_cast<float>(config_.sample_rate_Hz);
  const float gyro_std_counts = config_.still_gyro_std_dps * kDegToRad / scale_.gyro_rad_s_per_lsb;
  const float lsb_per_g = mpu9250::kAccelLsbPerG[chip_.accel_fs_sel];
  const float accel_std_counts = config_.still_accel_std_mg * 1e-3f * lsb_per_g;
  still_.samples_log2 = config_.window_log2;
  still_.gyro_var_max = squared_counts(gyro_std_counts);
  still_.accel_var_max = squared_counts(accel_std_counts);
  still_.accel_norm2_min = squared_counts((1.0f - config_.still_accel_norm_tol) * lsb_per_g);
  still_.accel_norm2_max = squared_counts((1.0f + config_.still_accel_norm_tol) * lsb_per_g);
  still_.runtime_step_max_q8 = static_cast<std::int32_t>(
      config_.runtime_bias_step_max_dps * kDegToRad / scale_.gyro_rad_s_per_lsb * 256.0f);
  const float reprobe = static_cast<float>(config_.reprobe_period_ms) * 1e-3f * rate;
  reprobe_cycles_ = reprobe < 1.0f ? 1u : static_cast<std::uint32_t>(reprobe);
  startup_cycles_ = static_cast<std::uint32_t>(config_.startup_timeout_s * rate);
}

void Acquisition::configure_filters(Channel& c) const {
  const auto rate = static_cast<float>(config_.sample_rate_Hz);
  c.madgwick.configure({config_.beta, rate});
  c.robust.configure(robust_settings(config_));
  c.robust_fixed.configure(
      {robust_settings(config_), scale_.gyro_rad_s_per_lsb / 256.0f, scale_.accel_mps2_per_lsb});
  c.fixed.configure({config_.beta, rate, scale_.gyro_rad_s_per_lsb / 256.0f});
}

void Acquisition::bring_up(std::uint8_t slot) {
  Channel& c = channels_[slot];
  c.since_cycle = cycles_;
  const ProbeReport probe = Mpu9250Driver::probe(*spi_, slot);
  c.who_am_i = probe.who_am_i;
  if (probe.result == ProbeResult::kWrongChip) {
    c.state = ChannelState::kWrongChip;
    c.reading.status = ImuStatus::kWrongChip;
    return;
  }
  if (probe.result != ProbeResult::kPresent || !Mpu9250Driver::configure(*spi_, slot, chip_)) {
    c.state = ChannelState::kAbsent;
    c.reading.status = ImuStatus::kAbsent;
    return;
  }
  c.state = ChannelState::kCalibrating;
  c.reading.status = ImuStatus::kNotInitialised;
  c.window = {};
  c.repeats = 0;
  c.consecutive_errors = 0;
  c.restart_filter = false;
}

void Acquisition::run_cycle(std::uint64_t cycle_start_us) {
  for (std::uint8_t k = 0; k < kImuCount; ++k) {
    Channel& c = channels_[k];
    c.reading.fresh = false;
    c.reading.timestamp_us = cycle_start_us + static_cast<std::uint64_t>(k) *
                                                  static_cast<std::uint64_t>(config_.slot_time_us);
    switch (c.state) {
      case ChannelState::kDisabled:
        break;
      case ChannelState::kAbsent:
      case ChannelState::kWrongChip:
        if (cycles_ - c.since_cycle >= reprobe_cycles_) {
          bring_up(k);
        }
        break;
      case ChannelState::kCalibrating:
      case ChannelState::kRunning:
        sample(k);
        break;
    }
  }
  ++cycles_;
}

void Acquisition::mark_absent(Channel& c, ImuStatus status) {
  c.state = ChannelState::kAbsent;
  c.reading.status = status;
  c.since_cycle = cycles_;
}

void Acquisition::sample(std::uint8_t slot) {
  Channel& c = channels_[slot];
  BurstData data;
  if (!Mpu9250Driver::read_burst(*spi_, slot, data)) {
    ++spi_errors_;
    ++c.spi_errors;
    c.reading.status = ImuStatus::kSpiError;
    if (++c.consecutive_errors >= config_.spi_error_limit) {
      mark_absent(c, ImuStatus::kSpiError);
    }
    return;
  }
  c.consecutive_errors = 0;
  if (idle_bus(data)) {
    mark_absent(c, ImuStatus::kAbsent);
    return;
  }
  const RawImuSample s = decode_burst(data);
  c.reading.raw = s;
  c.reading.fresh = true;
  const bool stuck = check_stuck(c, data);
  bool gyro_saturated = false, accel_saturated = false;
  for (int i = 0; i < 3; ++i) {
    gyro_saturated = gyro_saturated || is_limit(s.gyro[i]);
    accel_saturated = accel_saturated || is_limit(s.accel[i]);
  }
  // A chip pinned at full scale is also "stuck": saturated is the more telling status.
  if (gyro_saturated || (stuck && accel_saturated)) {
    c.reading.status = ImuStatus::kSaturated;
    c.restart_filter = true;
    return;
  }
  if (stuck) {
    c.reading.status = ImuStatus::kStale;
    c.restart_filter = true;
    return;
  }
  if (c.state == ChannelState::kCalibrating) {
    calibrating_step(c, s);
  } else {
    running_step(c, s, accel_saturated);
  }
}

// True once the accel and gyro bytes (not the temperature, which may sit still) have repeated
// stuck_samples - 1 times in a row.
bool Acquisition::check_stuck(Channel& c, const BurstData& data) const {
  const bool same =
      std::memcmp(c.previous, data, 6) == 0 && std::memcmp(c.previous + 8, data + 8, 6) == 0;
  std::memcpy(c.previous, data, sizeof data);
  c.repeats = same ? static_cast<std::uint8_t>(c.repeats < 255u ? c.repeats + 1u : 255u) : 0u;
  return c.repeats + 1 >= config_.stuck_samples;
}

void Acquisition::calibrating_step(Channel& c, const RawImuSample& s) {
  c.reading.status = ImuStatus::kNotInitialised;
  bool saturated = false;
  for (int i = 0; i < 3; ++i) {
    saturated = saturated || is_limit(s.accel[i]);
  }
  if (!saturated) {
    c.window.add(s);
    if (c.window.count >= (1 << still_.samples_log2)) {
      close_window(c);
      if (c.state == ChannelState::kRunning) {
        return;
      }
    }
  }
  if (cycles_ - c.since_cycle >= startup_cycles_ && !saturated) {
    // Never still long enough: run on the bias there is (0, or the one before an outage).
    restart_from_accel(c, s.accel[0], s.accel[1], s.accel[2]);
    c.state = ChannelState::kRunning;
    c.reading.status = ImuStatus::kOk;
  }
}

void Acquisition::running_step(Channel& c, const RawImuSample& s, bool accel_saturated) {
  if (c.restart_filter && !accel_saturated) {
    restart_from_accel(c, s.accel[0], s.accel[1], s.accel[2]);
    c.restart_filter = false;
  }
  if (!accel_saturated) {
    c.window.add(s);
    if (c.window.count >= (1 << still_.samples_log2)) {
      close_window(c);
    }
  }
  if (c.restart_filter) {  // gyro back, accelerometer still saturated: nothing to start from
    c.reading.status = ImuStatus::kSaturated;
    return;
  }
  update_filter(c, s, accel_saturated);
  c.reading.status = accel_saturated ? ImuStatus::kSaturated : ImuStatus::kOk;
}

bool Acquisition::window_is_still(const StillWindow& w) const {
  const std::int64_t n = w.count;
  const std::int64_t n2 = n * n;
  std::int64_t norm2 = 0;
  for (int i = 0; i < 3; ++i) {
    const std::int64_t g = w.gyro_sum[i], a = w.accel_sum[i];
    if (n * w.gyro_sq[i] - g * g > n2 * still_.gyro_var_max ||
        n * w.accel_sq[i] - a * a > n2 * still_.accel_var_max) {
      return false;
    }
    norm2 += a * a;
  }
  return norm2 >= n2 * still_.accel_norm2_min && norm2 <= n2 * still_.accel_norm2_max;
}

void Acquisition::close_window(Channel& c) {
  const StillWindow w = c.window;
  c.window = {};
  if (!window_is_still(w)) {
    return;
  }
  std::int32_t mean_q8[3];
  const int shift = still_.samples_log2 - 8;
  for (int i = 0; i < 3; ++i) {
    mean_q8[i] = shift >= 0
                     ? static_cast<std::int32_t>((w.gyro_sum[i] + ((1 << shift) >> 1)) >> shift)
                     : w.gyro_sum[i] * (1 << -shift);
  }
  if (c.state == ChannelState::kCalibrating) {
    std::memcpy(c.bias_q8, mean_q8, sizeof mean_q8);
    c.calibrated = true;
    ++c.bias_updates;
    restart_from_accel(c, static_cast<float>(w.accel_sum[0]), static_cast<float>(w.accel_sum[1]),
                       static_cast<float>(w.accel_sum[2]));
    c.state = ChannelState::kRunning;
    c.reading.status = ImuStatus::kOk;
    return;
  }
  for (int i = 0; i < 3; ++i) {
    const std::int32_t step = mean_q8[i] - c.bias_q8[i];
    if (step > still_.runtime_step_max_q8 || step < -still_.runtime_step_max_q8) {
      return;
    }
  }
  std::memcpy(c.bias_q8, mean_q8, sizeof mean_q8);
  c.calibrated = true;
  ++c.bias_updates;
  c.robust.clear_bias_estimate();
  c.robust_fixed.clear_bias_estimate();
}

void Acquisition::restart_from_accel(Channel& c, float ax, float ay, float az) {
  Quaternionf q;
  if (!madgwick_detail::orientation_from_accel(Eigen::Vector3f(ax, ay, az), q)) {
    return;
  }
  c.madgwick.reset_to(q);
  c.robust.reset_to(q);
  c.robust_fixed.reset_to(q);
  c.fixed.reset_to(q);
}

FilterInput Acquisition::filter_input(const RawImuSample& s, const std::int32_t (&bias_q8)[3],
                                      bool accel_saturated) const {
  const float g_unit = scale_.gyro_rad_s_per_lsb * (1.0f / 256.0f);
  const float a_unit = accel_saturated ? 0.0f : scale_.accel_mps2_per_lsb;
  FilterInput in;
  for (int i = 0; i < 3; ++i) {
    in.gyro_rad_s[i] = static_cast<float>(s.gyro[i] * 256 - bias_q8[i]) * g_unit;
    in.accel_mps2[i] = static_cast<float>(s.accel[i]) * a_unit;
  }
  return in;
}

void Acquisition::update_filter(Channel& c, const RawImuSample& s, bool accel_saturated) {
  const bool robust_fixed =
      config_.filter_mode == FilterMode::kRobust && robust_arithmetic_ == RobustArithmetic::kFixed;
  if (config_.filter_mode == FilterMode::kMadgwickFixed || robust_fixed) {
    const std::int32_t gyro_q8[3] = {s.gyro[0] * 256 - c.bias_q8[0], s.gyro[1] * 256 - c.bias_q8[1],
                                     s.gyro[2] * 256 - c.bias_q8[2]};
    const std::int32_t accel[3] = {accel_saturated ? 0 : s.accel[0],
                                   accel_saturated ? 0 : s.accel[1],
                                   accel_saturated ? 0 : s.accel[2]};
    if (robust_fixed) {
      c.robust_fixed.update(gyro_q8, accel);
    } else {
      c.fixed.update(gyro_q8, accel);
    }
    return;
  }
  const FilterInput in = filter_input(s, c.bias_q8, accel_saturated);
  if (config_.filter_mode == FilterMode::kRobust) {
    c.robust.update_imu(in.gyro_rad_s, in.accel_mps2);
  } else {
    c.madgwick.update_imu(in.gyro_rad_s, in.accel_mps2);
  }
}

Quaternionf Acquisition::quaternion(std::size_t slot) const {
  const Channel& c = channels_[slot];
  switch (config_.filter_mode) {
    case FilterMode::kRobust:
      return robust_arithmetic_ == RobustArithmetic::kFixed ? c.robust_fixed.quaternion()
                                                            : c.robust.quaternion();
    case FilterMode::kMadgwickFixed:
      return c.fixed.quaternion();
    case FilterMode::kMadgwick:
      break;
  }
  return c.madgwick.quaternion();
}

ChannelDiagnostics Acquisition::diagnostics(std::size_t slot) const {
  const Channel& c = channels_[slot];
  return {c.state,        c.calibrated, {c.bias_q8[0], c.bias_q8[1], c.bias_q8[2]},
          c.bias_updates, c.spi_errors, c.who_am_i};
}

std::uint16_t Acquisition::present_mask() const {
  std::uint16_t mask = 0;
  for (std::size_t k = 0; k < kImuCount; ++k) {
    const ChannelState s = channels_[k].state;
    if (s == ChannelState::kCalibrating || s == ChannelState::kRunning) {
      mask = static_cast<std::uint16_t>(mask | (1u << k));
    }
  }
  return mask;
}

}  // namespace plantar::imu_board
