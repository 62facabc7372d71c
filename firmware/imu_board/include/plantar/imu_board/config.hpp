// The IMU board's parameters. Defaults come from config/imu_board.toml through gen_config.py
// (kDefaultConfig in config_defaults.hpp, generated at build time); at run time they are
// parameters (parameters.hpp). valid() is the whole-object check every change goes through.
#pragma once

#include <cstdint>

#include "plantar/can/messages.hpp"

namespace plantar::imu_board {

inline constexpr std::uint8_t kImuCount = 13;
inline constexpr std::int32_t kAllImusMask = (1 << kImuCount) - 1;

// The DBC's value table is the one definition of the modes (ImuConfig.filter_mode).
using FilterMode = can::FilterMode;
inline constexpr std::uint32_t kFilterModeCount = 3;

struct ImuBoardConfig {
  std::int32_t node_id;
  // Acquisition.
  std::int32_t sample_rate_Hz;
  std::int32_t enabled_mask;
  std::int32_t slot_time_us;
  // Chip.
  std::int32_t gyro_range;
  std::int32_t accel_range;
  std::int32_t gyro_dlpf_cfg;
  std::int32_t accel_dlpf_cfg;
  // Filter.
  FilterMode filter_mode;
  float beta;               // madgwick, madgwick_fixed
  float accel_tau_s;        // robust (common/quasi_inertial_filter.hpp): accelerometer low-pass
  float bias_limit_dps;     // robust: clip of the bias estimate and of its in-motion update
  float rest_gyro_dps;      // robust: rest when the gyro stays this close to its low-pass ...
  float rest_min_s;         // ... (and the accelerometer within rest_accel_mps2) this long
  float motion_bias_tau_s;  // robust: weak in-motion bias update (0 = off)
  float rest_accel_mps2;
  float motion_gate_dps;  // robust: in-motion bias update only below this rate
  // Calibration.
  std::int32_t window_log2;
  float still_gyro_std_dps;
  float still_accel_std_mg;
  float still_accel_norm_tol;
  float runtime_bias_step_max_dps;
  float startup_timeout_s;
  // Faults.
  std::int32_t stuck_samples;
  std::int32_t spi_error_limit;
  std::int32_t reprobe_period_ms;
  // Streaming.
  std::int32_t raw_rate_Hz;
};

constexpr bool in(std::int32_t v, std::int32_t lo, std::int32_t hi) {
  return v >= lo && v <= hi;
}
constexpr bool in(float v, float lo, float hi) {
  return v >= lo && v <= hi;  // false for NaN
}

// The ranges the firmware can honour (the DBC's where a message carries the value).
constexpr bool valid(const ImuBoardConfig& c) {
  return in(c.node_id, 1, 63) && in(c.sample_rate_Hz, 50, 1000) &&
         in(c.enabled_mask, 0, kAllImusMask) && in(c.slot_time_us, 0, 1000) &&
         c.slot_time_us * kImuCount < 1000000 / c.sample_rate_Hz && in(c.gyro_range, 0, 3) &&
         in(c.accel_range, 0, 3) && in(c.gyro_dlpf_cfg, 1, 6) && in(c.accel_dlpf_cfg, 0, 7) &&
         static_cast<std::uint32_t>(c.filter_mode) < kFilterModeCount && in(c.beta, 0.0f, 1.0f) &&
         in(c.accel_tau_s, 0.05f, 60.0f) && in(c.bias_limit_dps, 0.0f, 100.0f) &&
         in(c.rest_gyro_dps, 0.0f, 90.0f) && in(c.rest_min_s, 0.01f, 60.0f) &&
         in(c.motion_bias_tau_s, 0.0f, 1000.0f) && in(c.rest_accel_mps2, 0.0f, 20.0f) &&
         in(c.motion_gate_dps, 0.0f, 2000.0f) && in(c.window_log2, 4, 12) &&
         in(c.still_gyro_std_dps, 0.0f, 100.0f) && in(c.still_accel_std_mg, 0.0f, 1000.0f) &&
         in(c.still_accel_norm_tol, 0.0f, 0.5f) && in(c.runtime_bias_step_max_dps, 0.0f, 100.0f) &&
         in(c.startup_timeout_s, 0.0f, 60.0f) && in(c.stuck_samples, 2, 100) &&
         in(c.spi_error_limit, 1, 100) && in(c.reprobe_period_ms, 1, 60000) &&
         in(c.raw_rate_Hz, 0, 100);
}

}  // namespace plantar::imu_board
