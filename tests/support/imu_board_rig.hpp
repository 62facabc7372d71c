// The IMU board on the host for tests, experiments and the replay recorder: 13 simulated
// MPU-9250s (sim/) on the sim SPI bus, each on its own motion, read by the board's Acquisition.
// Cycle k runs at t = k / sample_rate: the chips sample up to t, then the acquisition reads them.
// Optionally every SPI transfer is recorded (the QEMU replay input).
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "plantar/hw/sim/sim_imu_board.hpp"
#include "plantar/imu_board/acquisition.hpp"
#include "plantar/imu_board/config_defaults.hpp"

namespace plantar::test {

namespace ib = plantar::imu_board;
namespace ps = plantar::sim;

// Foot-like motions: rest for rest_s (start-up calibration), then each link sways with its own
// amplitude (0.15..0.5 rad), frequency (0.5..1.4 Hz) and phase.
inline std::vector<ps::MotionProfile> foot_link_profiles(double rest_s) {
  std::vector<ps::MotionProfile> p;
  for (int k = 0; k < ib::kImuCount; ++k) {
    ps::MotionProfile m = ps::motions::sway(rest_s, 0.15 + 0.03 * k, 0.5 + 0.07 * k);
    m.roll.offset_rad = 0.05 * (k % 5) - 0.1;
    m.pitch.offset_rad = 0.04 * (k % 4);
    for (auto& s : m.pitch.sines) {
      s.phase_rad += 0.5 * k;
    }
    p.push_back(m);
  }
  return p;
}

inline std::vector<ps::MotionProfile> rest_profiles() {
  std::vector<ps::MotionProfile> p;
  for (int k = 0; k < ib::kImuCount; ++k) {
    p.push_back(ps::motions::rest(0.05 * k - 0.3, 0.2 - 0.03 * k));
  }
  return p;
}

// Angle between the estimated and the true gravity direction in the sensor frame, rad.
inline double inclination_error_rad(const Quaternionf& estimate, const Quaterniond& truth) {
  const Eigen::Vector3d z(0, 0, 1);
  const Eigen::Vector3d a = estimate.cast<double>().normalized().conjugate().rotate(z);
  const Eigen::Vector3d b = truth.conjugate().rotate(z);
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

struct ImuRig {
  ps::ImuSensorParams params = ps::load_imu_sensor_params(ps::default_imu_config_path());
  std::vector<std::unique_ptr<ps::ProfileMotion>> motions;
  std::unique_ptr<hw::sim::SimImuBoard> board;
  std::unique_ptr<hw::sim::RecordingSpiMaster> recorder;
  std::unique_ptr<ib::Acquisition> acq;
  ib::ImuBoardConfig config = ib::kDefaultConfig;
  std::uint64_t cycle = 0;

  ImuRig(const std::vector<ps::MotionProfile>& profiles, const ib::ImuBoardConfig& c,
         std::uint64_t seed = 1, bool record = false,
         ib::RobustArithmetic arithmetic = ib::kBoardRobustArithmetic)
      : config(c) {
    std::vector<const ps::MotionSource*> sources;
    for (const auto& p : profiles) {
      motions.push_back(std::make_unique<ps::ProfileMotion>(p));
      sources.push_back(motions.back().get());
    }
    board = std::make_unique<hw::sim::SimImuBoard>(params, sources, seed);
    hw::SpiMaster* spi = &board->spi();
    if (record) {
      recorder = std::make_unique<hw::sim::RecordingSpiMaster>(board->spi());
      spi = recorder.get();
    }
    acq = std::make_unique<ib::Acquisition>(*spi);
    acq->use_robust_arithmetic(arithmetic);
    if (!acq->start(config)) {
      throw std::invalid_argument("ImuRig: invalid IMU board configuration");
    }
  }

  double time_of(std::uint64_t k) const {
    return static_cast<double>(k) / static_cast<double>(acq->config().sample_rate_Hz);
  }
  std::uint64_t time_us_of(std::uint64_t k) const {
    return static_cast<std::uint64_t>(std::llround(time_of(k) * 1e6));
  }
  // One acquisition cycle; returns its time.
  double step() {
    const double t = time_of(cycle);
    board->advance_to(t);
    acq->run_cycle(time_us_of(cycle));
    ++cycle;
    return t;
  }
  template <typename PerCycle>
  void run(std::uint64_t cycles, PerCycle&& per_cycle) {
    for (std::uint64_t i = 0; i < cycles; ++i) {
      const double t = step();
      per_cycle(t);
    }
  }
  void run(std::uint64_t cycles) {
    run(cycles, [](double) {});
  }
  // Inclination error of IMU k now (its truth at the sample it last read).
  double inclination_error(std::size_t k) const {
    return inclination_error_rad(acq->quaternion(k), board->imu(k).truth().q_earth_sensor);
  }
};

}  // namespace plantar::test
