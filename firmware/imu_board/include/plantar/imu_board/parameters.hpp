// The IMU board's parameters over CAN (ParamRequest / ParamResponse): every ImuBoardConfig field,
// bound by firmware/node's typed table, checked entry by entry and then as a whole by valid()
// (config.hpp). Index map (stable; only appended):
//   0x2000 acquisition: 0 sample_rate_Hz, 1 enabled_mask, 2 slot_time_us
//   0x2001 filter:      0 mode, 1 beta, 2 accel_tau_s, 3 bias_limit_dps, 4 rest_gyro_dps,
//                       5 rest_min_s, 6 motion_bias_tau_s, 7 rest_accel_mps2, 8 motion_gate_dps
//                       (issue 27: subindices 2, 4, 5, 6 were the old robust mode's
//                       bias_gain_rad_s2, rejection_deg, recovery_s, rejection_reference_s; the
//                       mode was replaced, its parameters with it; 7 and 8 appended)
//   0x2002 chip:        0 gyro_range, 1 accel_range, 2 gyro_dlpf_cfg, 3 accel_dlpf_cfg
//   0x2003 calibration: 0 window_log2, 1 still_gyro_std_dps, 2 still_accel_std_mg,
//                       3 still_accel_norm_tol, 4 runtime_bias_step_max_dps, 5 startup_timeout_s
//   0x2004 faults:      0 stuck_samples, 1 spi_error_limit, 2 reprobe_period_ms
//   0x2005 stream:      0 raw_rate_Hz
//   0x2006 node:        0 node_id (read-only)
//   0x1010 sub 1: write the u32 "save" (0x65766173) to store the parameters (CiA 301 style).
#pragma once

#include <array>
#include <cstdint>

#include "plantar/imu_board/config.hpp"
#include "plantar/node/parameters.hpp"

namespace plantar::imu_board {

inline constexpr std::uint16_t kStoreIndex = 0x1010;
inline constexpr std::uint8_t kStoreSubindex = 1;
inline constexpr std::uint32_t kStoreSignature = 0x65766173u;  // "save", little-endian

namespace params {
using node::enum_param;
using node::f32_param;
using node::i32_param;
using C = ImuBoardConfig;

inline constexpr std::array<node::ParamEntry<ImuBoardConfig>, 27> kEntries{{
    i32_param<&C::sample_rate_Hz>(0x2000, 0, "sample_rate_Hz", 50, 1000),
    i32_param<&C::enabled_mask>(0x2000, 1, "enabled_mask", 0, kAllImusMask),
    i32_param<&C::slot_time_us>(0x2000, 2, "slot_time_us", 0, 1000),
    enum_param<&C::filter_mode>(0x2001, 0, "filter_mode", kFilterModeCount),
    f32_param<&C::beta>(0x2001, 1, "beta", 0.0f, 1.0f),
    f32_param<&C::accel_tau_s>(0x2001, 2, "accel_tau_s", 0.05f, 60.0f),
    f32_param<&C::bias_limit_dps>(0x2001, 3, "bias_limit_dps", 0.0f, 100.0f),
    f32_param<&C::rest_gyro_dps>(0x2001, 4, "rest_gyro_dps", 0.0f, 90.0f),
    f32_param<&C::rest_min_s>(0x2001, 5, "rest_min_s", 0.01f, 60.0f),
    f32_param<&C::motion_bias_tau_s>(0x2001, 6, "motion_bias_tau_s", 0.0f, 1000.0f),
    f32_param<&C::rest_accel_mps2>(0x2001, 7, "rest_accel_mps2", 0.0f, 20.0f),
    f32_param<&C::motion_gate_dps>(0x2001, 8, "motion_gate_dps", 0.0f, 2000.0f),
    i32_param<&C::gyro_range>(0x2002, 0, "gyro_range", 0, 3),
    i32_param<&C::accel_range>(0x2002, 1, "accel_range", 0, 3),
    i32_param<&C::gyro_dlpf_cfg>(0x2002, 2, "gyro_dlpf_cfg", 1, 6),
    i32_param<&C::accel_dlpf_cfg>(0x2002, 3, "accel_dlpf_cfg", 0, 7),
    i32_param<&C::window_log2>(0x2003, 0, "window_log2", 4, 12),
    f32_param<&C::still_gyro_std_dps>(0x2003, 1, "still_gyro_std_dps", 0.0f, 100.0f),
    f32_param<&C::still_accel_std_mg>(0x2003, 2, "still_accel_std_mg", 0.0f, 1000.0f),
    f32_param<&C::still_accel_norm_tol>(0x2003, 3, "still_accel_norm_tol", 0.0f, 0.5f),
    f32_param<&C::runtime_bias_step_max_dps>(0x2003, 4, "runtime_bias_step_max_dps", 0.0f, 100.0f),
    f32_param<&C::startup_timeout_s>(0x2003, 5, "startup_timeout_s", 0.0f, 60.0f),
    i32_param<&C::stuck_samples>(0x2004, 0, "stuck_samples", 2, 100),
    i32_param<&C::spi_error_limit>(0x2004, 1, "spi_error_limit", 1, 100),
    i32_param<&C::reprobe_period_ms>(0x2004, 2, "reprobe_period_ms", 1, 60000),
    i32_param<&C::raw_rate_Hz>(0x2005, 0, "raw_rate_Hz", 0, 100),
    i32_param<&C::node_id>(0x2006, 0, "node_id", 1, 63, node::ParamAccess::kReadOnly),
}};

inline bool valid_config(const ImuBoardConfig& c) {
  return valid(c);
}

}  // namespace params

inline constexpr node::ParamTable<ImuBoardConfig, 27> kParamTable{params::kEntries,
                                                                  &params::valid_config};

}  // namespace plantar::imu_board
