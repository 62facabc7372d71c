// The IMU board's replay scenario: the configuration and the cycle loop shared by the host
// recorder (tests/imu_board/record_imu_replay.cpp) and the QEMU replay test and benchmark
// (tests/arm/): a fresh Acquisition reading recorded SPI transfers must produce the host build's
// statuses and quaternions. Firmware subset: no heap.
//
// Scenario (1 kHz, kCycles cycles): rest for the 64-sample start-up window, then every link sways
// (cycles kMotionStart..kFaultStart-1: all 13 IMUs running, the range the benchmark measures);
// from kFaultStart on, IMU 3 takes impacts that saturate it, IMU 7 sticks, IMU 12 disappears and
// IMU 5 is pinned at full scale.
#pragma once

#include <cstdint>

#include "plantar/imu_board/acquisition.hpp"
#include "plantar/imu_board/config_defaults.hpp"

namespace plantar::test::imu_replay {

inline constexpr std::uint32_t kCycles = 400;
inline constexpr std::uint32_t kMotionStart = 70;
inline constexpr std::uint32_t kFaultStart = 300;
inline constexpr std::uint32_t kCheckpointEvery = 25;
inline constexpr std::uint32_t kCheckpoints = kCycles / kCheckpointEvery;
// Filter variants recorded and replayed: the three modes, then the robust mode in Q30 integers
// (what an FPU-less board runs for it, imu_board::RobustArithmetic).
inline constexpr std::uint32_t kModes = 4;
inline constexpr const char* kModeNames[kModes] = {"madgwick", "robust", "madgwick_fixed",
                                                   "robust_q30"};

inline imu_board::ImuBoardConfig config(imu_board::FilterMode mode) {
  imu_board::ImuBoardConfig c = imu_board::kDefaultConfig;
  c.window_log2 = 6;
  c.startup_timeout_s = 0.2f;
  // robust: a 50-sample start-up mean and 20 ms to rest, so that the short recording runs
  // through the filter's low-pass, rest and in-motion bias paths too (their cost does not depend
  // on these values).
  c.accel_tau_s = 0.05f;
  c.rest_min_s = 0.02f;
  c.filter_mode = mode;
  return c;
}

inline imu_board::FilterMode mode_of(std::uint32_t m) {
  return m == 3 ? imu_board::FilterMode::kRobust : static_cast<imu_board::FilterMode>(m);
}
inline imu_board::RobustArithmetic arithmetic_of(std::uint32_t m) {
  return m == 3 ? imu_board::RobustArithmetic::kFixed : imu_board::RobustArithmetic::kFloat;
}
// Starts `acq` in variant m.
inline bool start_variant(imu_board::Acquisition& acq, std::uint32_t m) {
  acq.use_robust_arithmetic(arithmetic_of(m));
  return acq.start(config(mode_of(m)));
}

inline std::uint64_t cycle_us(std::uint32_t k) {
  return static_cast<std::uint64_t>(k) * 1000u;
}

// What is compared at a checkpoint (after the cycle's run_cycle).
struct Checkpoint {
  std::uint32_t cycle;
  std::uint8_t status[imu_board::kImuCount];
  float q[imu_board::kImuCount][4];
};

inline Checkpoint checkpoint_of(const imu_board::Acquisition& acq, std::uint32_t cycle) {
  Checkpoint c{};
  c.cycle = cycle;
  for (std::size_t k = 0; k < imu_board::kImuCount; ++k) {
    c.status[k] = static_cast<std::uint8_t>(acq.reading(k).status);
    const Quaternionf q = acq.quaternion(k);
    c.q[k][0] = q.w;
    c.q[k][1] = q.x;
    c.q[k][2] = q.y;
    c.q[k][3] = q.z;
  }
  return c;
}

// Runs the scenario's cycles on `acq` (started by the caller); on_checkpoint(index, checkpoint)
// every kCheckpointEvery cycles.
template <typename OnCheckpoint>
void run(imu_board::Acquisition& acq, OnCheckpoint&& on_checkpoint) {
  for (std::uint32_t k = 0; k < kCycles; ++k) {
    acq.run_cycle(cycle_us(k));
    if ((k + 1) % kCheckpointEvery == 0) {
      on_checkpoint((k + 1) / kCheckpointEvery - 1, checkpoint_of(acq, k));
    }
  }
}

}  // namespace plantar::test::imu_replay
