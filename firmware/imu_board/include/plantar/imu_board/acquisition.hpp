// The IMU board's acquisition: a deterministic schedule that reads every enabled MPU-9250 once per
// cycle (slot order 0..12, one 15-byte burst each, at the configured 50..1000 Hz), timestamps the
// samples, calibrates the gyro bias on still windows (at start-up and whenever the link rests
// again), runs one orientation filter per IMU and keeps a status per IMU.
//
// Per-IMU state machine: disabled (not in enabled_mask) | absent / wrong chip (probe failed; probed
// again every reprobe_period_ms) -> calibrating (quaternion invalid until the first still window,
// or running uncalibrated after startup_timeout_s) -> running. While running, each sample is
// checked before it reaches the filter:
//   - transfer failed: status spi_error; spi_error_limit in a row -> absent;
//   - every byte 0xFF or 0x00 (MISO idle: the chip is gone): absent at once;
//   - accel and gyro bytes identical stuck_samples times in a row: stale (stuck chip);
//   - an axis at the int16 limits: saturated. A saturated gyro stops the filter; a saturated
//     accelerometer only its feedback (gyro integration goes on).
// Any status but ok marks the quaternion invalid in the same cycle; after a stuck or gyro-
// saturated stretch the filter restarts from the accelerometer. Channels share nothing but the
// SPI bus: a fault in one IMU changes no bit of another's output.
//
// Still windows (2^window_log2 valid samples, integer sums): still when each gyro and accel axis
// has a standard deviation below its threshold and |mean accel| is within still_accel_norm_tol of
// 1 g; the gyro bias is then the window's mean (at start-up unconditionally, later only if it
// moves the bias by at most runtime_bias_step_max_dps per axis: a slow steady rotation must not
// become a bias). Bias and corrected gyro are kept in counts x 256.
//
// Filters (config filter_mode): Madgwick (float, DESIGN.md §5), robust (float: strapdown gyro,
// accelerometer low-passed in an almost-inertial frame, bias at rest and weakly in motion, after
// VQF: common/quasi_inertial_filter.hpp), madgwick_fixed (Q30 integers: common/madgwick_fixed.hpp,
// for the FPU-less Cortex-M3). On an FPU-less MCU the robust mode runs the same filter in integers
// (common/quasi_inertial_fixed.hpp): same mode, same defaults on every board. Saturated samples
// never reach a filter as truth: a saturated gyro stops it (restart from the accelerometer
// afterwards), a saturated accelerometer is passed as zero (gyro only). Firmware subset: no heap,
// no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "plantar/can/messages.hpp"
#include "plantar/common/madgwick.hpp"
#include "plantar/common/madgwick_fixed.hpp"
#include "plantar/common/quasi_inertial_filter.hpp"
#include "plantar/common/quasi_inertial_fixed.hpp"
#include "plantar/hw/spi.hpp"
#include "plantar/imu_board/config.hpp"
#include "plantar/imu_board/mpu9250_driver.hpp"

namespace plantar::imu_board {

using ImuStatus = can::ImuStatus;

enum class ChannelState : std::uint8_t { kDisabled, kAbsent, kWrongChip, kCalibrating, kRunning };

struct ImuReading {
  std::uint64_t timestamp_us = 0;  // the slot's burst in the schedule: cycle start + k slot_time
  ImuStatus status = ImuStatus::kNotInitialised;  // ok = the quaternion is valid
  RawImuSample raw{};                             // the latest sample read
  bool fresh = false;                             // a sample was read in the latest cycle
};

struct ChannelDiagnostics {
  ChannelState state;
  bool calibrated;  // the bias comes from a still window
  std::int32_t gyro_bias_q8[3];
  std::uint32_t bias_updates;  // still windows that set the bias
  std::uint32_t spi_errors;
  std::uint8_t who_am_i;  // the latest probe's answer
};

// Integer sums over one still-detection window.
struct StillWindow {
  std::int32_t count = 0;
  std::int32_t gyro_sum[3] = {};
  std::int32_t accel_sum[3] = {};
  std::int64_t gyro_sq[3] = {};
  std::int64_t accel_sq[3] = {};

  void add(const RawImuSample& s) {
    for (int i = 0; i < 3; ++i) {
      gyro_sum[i] += s.gyro[i];
      accel_sum[i] += s.accel[i];
      gyro_sq[i] += static_cast<std::int64_t>(s.gyro[i]) * s.gyro[i];
      accel_sq[i] += static_cast<std::int64_t>(s.accel[i]) * s.accel[i];
    }
    ++count;
  }
};

// The still criteria in counts (from the config and the chip's ranges).
struct StillCriteria {
  std::int32_t samples_log2 = 8;
  std::int64_t gyro_var_max = 0;  // counts²
  std::int64_t accel_var_max = 0;
  std::int64_t accel_norm2_min = 0;  // |mean accel|², counts²
  std::int64_t accel_norm2_max = 0;
  std::int32_t runtime_step_max_q8 = 0;  // counts x 256
};

// The robust filter's settings for a board configuration.
QuasiInertialSettings<float> robust_settings(const ImuBoardConfig& config);

// How the robust mode computes: in float (the host, FPU boards) or in Q30 integers (FPU-less
// MCUs, where soft float would not fit the cycle). The build picks it; tests may choose.
enum class RobustArithmetic : std::uint8_t { kFloat, kFixed };
#if defined(__arm__) && !defined(__ARM_FP)
inline constexpr RobustArithmetic kBoardRobustArithmetic = RobustArithmetic::kFixed;
#else
inline constexpr RobustArithmetic kBoardRobustArithmetic = RobustArithmetic::kFloat;
#endif

// What a float filter receives for one sample: bias-corrected gyro (rad/s) and accelerometer
// (m/s², zero while it is saturated).
struct FilterInput {
  Eigen::Vector3f gyro_rad_s;
  Eigen::Vector3f accel_mps2;
};

class Acquisition {
 public:
  explicit Acquisition(hw::SpiMaster& spi) : spi_(&spi) {}

  // The robust mode's arithmetic (default: the build's); call before start().
  void use_robust_arithmetic(RobustArithmetic a) { robust_arithmetic_ = a; }
  RobustArithmetic robust_arithmetic() const { return robust_arithmetic_; }

  // Validates the configuration, then probes and configures every enabled slot (calibration
  // starts). false, with nothing changed, for an invalid configuration.
  bool start(const ImuBoardConfig& config);
  // A new configuration while running: chips are reconfigured only when their settings (ranges,
  // DLPF, rate) change, the bias carried to the new gyro range; newly enabled slots are brought up;
  // a new filter mode starts from each IMU's current orientation. false, nothing changed, when
  // invalid.
  bool apply(const ImuBoardConfig& config);
  // One cycle of the schedule.
  void run_cycle(std::uint64_t cycle_start_us);

  const ImuReading& reading(std::size_t slot) const { return channels_[slot].reading; }
  // Orientation of IMU `slot` (sensor frame in the earth frame), from the active filter.
  Quaternionf quaternion(std::size_t slot) const;
  ChannelDiagnostics diagnostics(std::size_t slot) const;
  // Slots whose chip answers (calibrating or running).
  std::uint16_t present_mask() const;
  std::uint32_t spi_error_count() const { return spi_errors_; }
  std::uint64_t cycles() const { return cycles_; }
  const ImuBoardConfig& config() const { return config_; }
  const ImuScale& scale() const { return scale_; }
  // The float filters' input for a sample, as update_filter computes it (for checks against a
  // reference implementation).
  FilterInput filter_input(const RawImuSample& s, const std::int32_t (&bias_q8)[3],
                           bool accel_saturated) const;

 private:
  struct Channel {
    ChannelState state = ChannelState::kDisabled;
    ImuReading reading{};
    Madgwickf madgwick{};
    QuasiInertialFilterf robust{};
    QuasiInertialFixed robust_fixed{};
    MadgwickFixed fixed{};
    StillWindow window{};
    std::int32_t bias_q8[3] = {};
    bool calibrated = false;
    bool restart_filter = false;  // after a stuck or gyro-saturated stretch
    std::uint8_t previous[mpu9250::kBurstLength] = {};
    std::uint8_t repeats = 0;
    std::uint8_t consecutive_errors = 0;
    std::uint8_t who_am_i = 0;
    std::uint32_t spi_errors = 0;
    std::uint32_t bias_updates = 0;
    std::uint64_t since_cycle = 0;  // probe (absent) or bring-up (calibrating) cycle
  };

  void derive_settings();
  void configure_filters(Channel& c) const;
  void bring_up(std::uint8_t slot);
  void sample(std::uint8_t slot);
  void mark_absent(Channel& c, ImuStatus status);
  bool check_stuck(Channel& c, const BurstData& data) const;
  void calibrating_step(Channel& c, const RawImuSample& s);
  void running_step(Channel& c, const RawImuSample& s, bool accel_saturated);
  void close_window(Channel& c);
  bool window_is_still(const StillWindow& w) const;
  void restart_from_accel(Channel& c, float ax, float ay, float az);
  void update_filter(Channel& c, const RawImuSample& s, bool accel_saturated);

  hw::SpiMaster* spi_;
  RobustArithmetic robust_arithmetic_ = kBoardRobustArithmetic;
  ImuBoardConfig config_{};
  Mpu9250Settings chip_{};
  ImuScale scale_{};
  StillCriteria still_{};
  std::uint32_t reprobe_cycles_ = 100;
  std::uint32_t startup_cycles_ = 3000;
  std::array<Channel, kImuCount> channels_{};
  std::uint32_t spi_errors_ = 0;
  std::uint64_t cycles_ = 0;
};

}  // namespace plantar::imu_board
