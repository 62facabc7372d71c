// QEMU instruction counts of the IMU board (issue 6, Measure; label bench, collected by
// ./plantar bench), on the recorded SPI traffic of imu_replay_data.hpp:
//   imu_board_cycle_<mode>: one full acquisition cycle - 13 burst reads (15-byte transfers
//     through the replay SPI master), decoding, fault checks, still-window sums and 13 filter
//     updates - averaged over the cycles in which all 13 IMUs run (kMotionStart..kFaultStart);
//   imu_board_filter_update_<mode>: one filter update alone, on the same samples (13 IMUs).
// Mode robust_q30 is the robust mode as an FPU-less board runs it (Q30 integers, issue 27).
// Bars: 13 IMUs at 1 kHz in <= 50 % of an 80 MHz Cortex-M3 = 40 000 instructions per cycle
// (issue 6; the Cortex-M3 meets it with the Q30 modes, not with soft float); Cortex-M4F float
// <= 15 000 (issue 27).
#include <cstdint>

#include "imu_replay_mcu.hpp"
#include "plantar/hw/mcu/instruction_counter.hpp"

namespace {

namespace ib = plantar::imu_board;
namespace replay = plantar::test::imu_replay;
namespace data = plantar::test::imu_replay_data;
using plantar::hw::mcu::measure_instructions;

using replay::fresh_recording;
using replay::g_acq;
using replay::g_spi;

// The samples of the measured range, decoded once (13 per cycle), for the filter-only counts.
constexpr std::uint32_t kFilterCycles = 100;
ib::RawImuSample g_samples[kFilterCycles][ib::kImuCount];

const char* const kCycleNames[replay::kModes] = {
    "imu_board_cycle_madgwick", "imu_board_cycle_robust", "imu_board_cycle_madgwick_fixed",
    "imu_board_cycle_robust_q30"};
const char* const kFilterNames[replay::kModes] = {
    "imu_board_filter_update_madgwick", "imu_board_filter_update_robust",
    "imu_board_filter_update_madgwick_fixed", "imu_board_filter_update_robust_q30"};

void start_mode(std::uint32_t m) {
  g_spi = fresh_recording();
  replay::start_variant(g_acq, m);
  for (std::uint32_t k = 0; k < replay::kMotionStart; ++k) {
    g_acq.run_cycle(replay::cycle_us(k));
  }
}

void bench_cycle(std::uint32_t m) {
  start_mode(m);
  measure_instructions(
      kCycleNames[m], replay::kFaultStart - replay::kMotionStart,
      [](std::uint32_t i) { g_acq.run_cycle(replay::cycle_us(replay::kMotionStart + i)); });
}

// Each mode's filter exactly as the acquisition drives it (bias-corrected counts x 256).
void bench_filter(std::uint32_t m) {
  const float rate = 1000.0f;
  const ib::ImuScale scale = g_acq.scale();
  const float g_unit = scale.gyro_rad_s_per_lsb / 256.0f;
  const float beta = ib::kDefaultConfig.beta;
  plantar::Madgwickf madgwick;
  madgwick.configure({beta, rate});
  plantar::QuasiInertialFilterf robust;
  // The recording's settings (imu_replay.hpp): past the start-up mean after 50 samples.
  const plantar::QuasiInertialSettings<float> robust_settings =
      ib::robust_settings(replay::config(ib::FilterMode::kRobust));
  robust.configure(robust_settings);
  plantar::QuasiInertialFixed robust_q30;
  robust_q30.configure({robust_settings, g_unit, scale.accel_mps2_per_lsb});
  plantar::MadgwickFixed fixed;
  fixed.configure({beta, rate, g_unit});
  volatile float sink = 0.0f;
  measure_instructions(kFilterNames[m], kFilterCycles * ib::kImuCount, [&](std::uint32_t i) {
    const ib::RawImuSample& s = g_samples[i / ib::kImuCount][i % ib::kImuCount];
    const std::int32_t g[3] = {s.gyro[0] * 256, s.gyro[1] * 256, s.gyro[2] * 256};
    const std::int32_t a[3] = {s.accel[0], s.accel[1], s.accel[2]};
    if (m == 2) {
      fixed.update(g, a);
      sink = static_cast<float>(fixed.q30()[0]);
      return;
    }
    if (m == 3) {
      robust_q30.update(g, a);
      std::int32_t q[4] = {};
      robust_q30.q30(q);
      sink = static_cast<float>(q[0]);
      return;
    }
    const Eigen::Vector3f gf(static_cast<float>(g[0]) * g_unit, static_cast<float>(g[1]) * g_unit,
                             static_cast<float>(g[2]) * g_unit);
    const Eigen::Vector3f af(static_cast<float>(a[0]) * scale.accel_mps2_per_lsb,
                             static_cast<float>(a[1]) * scale.accel_mps2_per_lsb,
                             static_cast<float>(a[2]) * scale.accel_mps2_per_lsb);
    if (m == 1) {
      robust.update_imu(gf, af);
      sink = robust.quaternion().w;
    } else {
      madgwick.update_imu(gf, af);
      sink = madgwick.quaternion().w;
    }
  });
  (void)sink;
}

}  // namespace

int main() {
  // Collect the measured range's samples once.
  start_mode(0);
  for (std::uint32_t k = 0; k < kFilterCycles; ++k) {
    g_acq.run_cycle(replay::cycle_us(replay::kMotionStart + k));
    for (std::size_t j = 0; j < ib::kImuCount; ++j) {
      g_samples[k][j] = g_acq.reading(j).raw;
    }
  }
  for (std::uint32_t m = 0; m < replay::kModes; ++m) {
    bench_cycle(m);
    bench_filter(m);
  }
  return 0;
}
