// Issue 6, item 6: the IMU board's acquisition and filters, on the MCU under QEMU, process SPI
// traffic recorded from the sim and match the host build.
//
// imu_replay_data.hpp (tests/imu_board/record_imu_replay.cpp, host build) holds every SPI
// transfer of the scenario in tests/support/imu_replay.hpp (start-up probe and configuration,
// calibration, swaying links, then impacts, a stuck, a vanished and a pinned IMU) and the host's
// statuses and quaternions at 16 checkpoints for each filter mode. Here a fresh Acquisition per
// mode reads the recording through hw::ReplaySpiMaster: every transfer must be the recorded one,
// every status equal, every quaternion component within 1e-6 of the host's. Prints the worst
// deviation per mode; exit code 0 on a match.
#include <cstdint>

#include "imu_replay_mcu.hpp"
#include "plantar/hw/mcu/semihost.hpp"
#include "semihost_print.hpp"

namespace {

namespace ib = plantar::imu_board;
namespace replay = plantar::test::imu_replay;
namespace data = plantar::test::imu_replay_data;
using plantar::hw::mcu::semihost_write;
using plantar::test::write_sci;
using plantar::test::write_uint;

constexpr float kTolerance = 1e-6f;
using replay::kModeNames;

using replay::fresh_recording;
using replay::g_acq;
using replay::g_spi;

struct Outcome {
  float worst = 0.0f;
  std::uint32_t status_mismatches = 0;
  std::uint32_t out_of_tolerance = 0;
  std::uint32_t compared = 0;
};

Outcome replay_mode(std::uint32_t m) {
  Outcome o;
  g_spi = fresh_recording();
  if (!replay::start_variant(g_acq, m)) {
    o.status_mismatches = 1;
    return o;
  }
  replay::run(g_acq, [&](std::uint32_t index, const replay::Checkpoint& got) {
    const replay::Checkpoint& want = data::kExpected[m][index];
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      o.status_mismatches += got.status[k] != want.status[k] ? 1u : 0u;
      for (int i = 0; i < 4; ++i) {
        const float d =
            got.q[k][i] > want.q[k][i] ? got.q[k][i] - want.q[k][i] : want.q[k][i] - got.q[k][i];
        o.worst = d > o.worst ? d : o.worst;
        o.out_of_tolerance += !(d <= kTolerance) ? 1u : 0u;  // NaN fails too
        ++o.compared;
      }
    }
  });
  return o;
}

}  // namespace

int main() {
  bool ok = true;
  for (std::uint32_t m = 0; m < replay::kModes; ++m) {
    const Outcome o = replay_mode(m);
    const bool spi_ok = g_spi.mismatches() == 0u && g_spi.remaining() == 0u;
    const bool mode_ok = spi_ok && o.status_mismatches == 0u && o.out_of_tolerance == 0u;
    ok = ok && mode_ok;
    semihost_write("imu-board replay, ");
    semihost_write(kModeNames[m]);
    semihost_write(": ");
    write_uint(replay::kCycles);
    semihost_write(" cycles, ");
    write_uint(o.compared);
    semihost_write(" quaternion components, worst |difference| ");
    write_sci(o.worst);
    semihost_write(", status mismatches ");
    write_uint(o.status_mismatches);
    semihost_write(", SPI transfers differing ");
    write_uint(g_spi.mismatches());
    semihost_write(", left ");
    write_uint(static_cast<std::uint32_t>(g_spi.remaining()));
    semihost_write(mode_ok ? ": MATCHES the host\n" : ": DIFFERS from the host\n");
  }
  return ok ? 0 : 1;
}
