// The IMU board's acquisition on 13 simulated MPU-9250s: the schedule (one burst per enabled IMU
// per cycle, timestamps), start-up and run-time bias calibration against the chips' true biases,
// orientation tracking in every filter mode, and the bad-input bar of issue 6: an IMU that
// disappears, sticks or saturates is flagged and its quaternion invalid within 10 ms, while every
// other IMU's output stays bit for bit what it is in the same run without the fault.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "imu_board_rig.hpp"

namespace {

using plantar::test::ImuRig;
namespace ib = plantar::imu_board;
namespace ps = plantar::sim;
using ib::ImuStatus;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

ib::ImuBoardConfig with_mode(ib::FilterMode mode) {
  ib::ImuBoardConfig c = ib::kDefaultConfig;
  c.filter_mode = mode;
  return c;
}

// Bias of chip k in the acquisition's unit (counts x 256).
double true_bias_q8(const ImuRig& rig, std::size_t k, int axis) {
  return rig.board->imu(k).gyro_bias_rad_s()[axis] / rig.acq->scale().gyro_rad_s_per_lsb * 256.0;
}

}  // namespace

TEST(Acquisition, ReadsEveryEnabledImuOncePerCycleWithScheduledTimestamps) {
  ib::ImuBoardConfig c = ib::kDefaultConfig;
  c.enabled_mask = ib::kAllImusMask & ~(1 << 3);
  ImuRig rig(plantar::test::rest_profiles(), c);
  rig.run(10);
  const auto bytes = rig.board->bus().bytes_exchanged();
  const auto selections = rig.board->bus().selections();
  rig.run(1);
  EXPECT_EQ(rig.board->bus().selections() - selections, 12u);
  EXPECT_EQ(rig.board->bus().bytes_exchanged() - bytes, 12u * 15u);
  const std::uint64_t t_us = rig.time_us_of(rig.cycle - 1);
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    EXPECT_EQ(rig.acq->reading(k).timestamp_us, t_us + k * 20u);
    EXPECT_EQ(rig.acq->reading(k).fresh, k != 3);
  }
  EXPECT_EQ(rig.acq->reading(3).status, ImuStatus::kDisabled);
  EXPECT_EQ(rig.board->imu(3).register_value(0x1B), 0);  // never configured
  EXPECT_EQ(rig.acq->present_mask(), ib::kAllImusMask & ~(1 << 3));
}

// At rest the first still window (256 samples) gives each chip's bias to within the noise of its
// mean (gyro sigma ~2 counts at 92 Hz -> 0.13 counts over 256 samples; 1 count = 256 here) and
// the orientation from the window's mean accelerometer.
TEST(Acquisition, StartUpCalibrationFindsEachChipsBias) {
  ImuRig rig(plantar::test::rest_profiles(), ib::kDefaultConfig);
  rig.run(255);
  EXPECT_EQ(rig.acq->reading(0).status, ImuStatus::kNotInitialised);
  rig.run(1);
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    ASSERT_EQ(rig.acq->reading(k).status, ImuStatus::kOk) << k;
    const ib::ChannelDiagnostics d = rig.acq->diagnostics(k);
    EXPECT_TRUE(d.calibrated);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(d.gyro_bias_q8[axis], true_bias_q8(rig, k, axis), 0.6 * 256) << k << " " << axis;
    }
    EXPECT_LT(rig.inclination_error(k), 0.3 * kDeg) << k;
  }
  rig.run(2000);  // 2 s later at rest: still there
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    EXPECT_LT(rig.inclination_error(k), 0.5 * kDeg) << k;
  }
}

TEST(Acquisition, EveryFilterModeTracksSwayingLinks) {
  for (ib::FilterMode mode :
       {ib::FilterMode::kMadgwick, ib::FilterMode::kRobust, ib::FilterMode::kMadgwickFixed}) {
    ImuRig rig(plantar::test::foot_link_profiles(0.5), with_mode(mode));
    double sum2 = 0;
    int n = 0;
    rig.run(6000, [&](double t) {
      if (t < 1.5) {
        return;
      }
      for (std::size_t k = 0; k < ib::kImuCount; ++k) {
        ASSERT_EQ(rig.acq->reading(k).status, ImuStatus::kOk);
        const double e = rig.inclination_error(k);
        sum2 += e * e;
        ++n;
      }
    });
    const double rmse_deg = std::sqrt(sum2 / n) / kDeg;
    EXPECT_LT(rmse_deg, 0.3) << static_cast<int>(mode);
    std::printf("mode %d: inclination RMSE %.3f deg over 13 IMUs, 4.5 s of sway\n",
                static_cast<int>(mode), rmse_deg);
  }
}

// The robust mode as an FPU-less board computes it (Q30) against the float one, on the same
// sensor data: the two implementations of the same equations agree within 0.01° in inclination.
TEST(Acquisition, RobustModeAgreesInFloatAndQ30) {
  const ib::ImuBoardConfig c = with_mode(ib::FilterMode::kRobust);
  ImuRig a(plantar::test::foot_link_profiles(0.5), c, 7, false, ib::RobustArithmetic::kFloat);
  ImuRig b(plantar::test::foot_link_profiles(0.5), c, 7, false, ib::RobustArithmetic::kFixed);
  EXPECT_EQ(b.acq->robust_arithmetic(), ib::RobustArithmetic::kFixed);
  double worst = 0;
  for (int i = 0; i < 4000; ++i) {
    a.step();
    b.step();
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      ASSERT_EQ(a.acq->reading(k).status, b.acq->reading(k).status);
      if (a.acq->reading(k).status == ImuStatus::kOk) {
        worst = std::fmax(worst, plantar::test::inclination_error_rad(
                                     a.acq->quaternion(k), b.acq->quaternion(k).cast<double>()));
      }
    }
  }
  EXPECT_LT(worst, 0.01 * kDeg);
}

// A drifted bias (0.5 °/s more on each axis) is found by the next still window.
TEST(Acquisition, RunTimeStillWindowRecalibratesTheBias) {
  ImuRig rig(plantar::test::rest_profiles(), ib::kDefaultConfig);
  rig.run(300);
  const Eigen::Vector3d drift(0.5 * kDeg, -0.5 * kDeg, 0.5 * kDeg);
  rig.board->imu(2).set_gyro_bias_rad_s(rig.board->imu(2).gyro_bias_rad_s() + drift);
  const auto updates = rig.acq->diagnostics(2).bias_updates;
  rig.run(1000);
  const ib::ChannelDiagnostics d = rig.acq->diagnostics(2);
  EXPECT_GT(d.bias_updates, updates);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(d.gyro_bias_q8[axis], true_bias_q8(rig, 2, axis), 0.6 * 256);
  }
}

// While the links move no window is still: the bias keeps its start-up value.
TEST(Acquisition, MotionIsNotMistakenForBias) {
  ImuRig rig(plantar::test::foot_link_profiles(0.5), ib::kDefaultConfig);
  rig.run(600);
  std::vector<ib::ChannelDiagnostics> before;
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    before.push_back(rig.acq->diagnostics(k));
  }
  rig.run(4000);
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    EXPECT_EQ(rig.acq->diagnostics(k).bias_updates, before[k].bias_updates) << k;
  }
}

struct FaultCase {
  ps::ImuFault fault;
  ImuStatus expected;
};

// The bar of issue 6. Slot 4 fails 1.2 s into a run (links swaying); within 10 ms its status says
// so (its quaternion is invalid) and stays so while the fault lasts; the other twelve IMUs'
// quaternions and statuses equal, bit for bit, those of the same run without the fault.
TEST(Acquisition, FaultyImuFlaggedWithin10msOthersUnaffected) {
  const FaultCase cases[] = {{ps::ImuFault::kAbsent, ImuStatus::kAbsent},
                             {ps::ImuFault::kStuck, ImuStatus::kStale},
                             {ps::ImuFault::kSaturated, ImuStatus::kSaturated}};
  for (ib::FilterMode mode : {ib::FilterMode::kMadgwick, ib::FilterMode::kMadgwickFixed}) {
    for (const FaultCase& fc : cases) {
      ImuRig faulty(plantar::test::foot_link_profiles(0.5), with_mode(mode), 3);
      ImuRig clean(plantar::test::foot_link_profiles(0.5), with_mode(mode), 3);
      constexpr std::uint64_t kFaultCycle = 1200;
      int flagged_after = -1;
      for (std::uint64_t i = 0; i < 1300; ++i) {
        if (i == kFaultCycle) {
          faulty.board->imu(4).set_fault(fc.fault);
        }
        faulty.step();
        clean.step();
        if (i >= kFaultCycle && flagged_after < 0 &&
            faulty.acq->reading(4).status != ImuStatus::kOk) {
          flagged_after = static_cast<int>(i - kFaultCycle);
        }
        if (flagged_after >= 0) {
          ASSERT_EQ(faulty.acq->reading(4).status, fc.expected) << "cycle " << i;
        }
        for (std::size_t k = 0; k < ib::kImuCount; ++k) {
          if (k == 4) {
            continue;
          }
          const auto a = faulty.acq->quaternion(k), b = clean.acq->quaternion(k);
          ASSERT_TRUE(a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z) << k << " cycle " << i;
          ASSERT_EQ(faulty.acq->reading(k).status, clean.acq->reading(k).status);
        }
      }
      ASSERT_GE(flagged_after, 0);
      std::printf("mode %d fault %d: flagged %d ms after onset\n", static_cast<int>(mode),
                  static_cast<int>(fc.fault), flagged_after + 1);
      EXPECT_LE(flagged_after, 10) << "cycles (1 ms each) to flag";
    }
  }
}

TEST(Acquisition, ProbeReportsMissingAndWrongChipsAndAbsentOnesComeBack) {
  ImuRig rig(plantar::test::rest_profiles(), ib::kDefaultConfig, 5, false);
  // Faults before start: restart with them in place.
  rig.board->imu(1).set_fault(ps::ImuFault::kAbsent);
  rig.board->imu(2).set_fault(ps::ImuFault::kWrongWhoAmI);
  ASSERT_TRUE(rig.acq->start(ib::kDefaultConfig));
  EXPECT_EQ(rig.acq->reading(1).status, ImuStatus::kAbsent);
  EXPECT_EQ(rig.acq->reading(2).status, ImuStatus::kWrongChip);
  EXPECT_EQ(rig.acq->diagnostics(2).who_am_i, rig.params.wrong_who_am_i);
  EXPECT_EQ(rig.acq->present_mask(), ib::kAllImusMask & ~0b110);
  rig.run(50);
  rig.board->imu(1).set_fault(ps::ImuFault::kNone);
  rig.run(100);  // re-probed within reprobe_period_ms = 100 ms
  EXPECT_EQ(rig.acq->diagnostics(1).state, ib::ChannelState::kCalibrating);
  rig.run(300);
  EXPECT_EQ(rig.acq->reading(1).status, ImuStatus::kOk);
  EXPECT_EQ(rig.acq->reading(2).status, ImuStatus::kWrongChip);
}

TEST(Acquisition, BusErrorsAreCountedThenTheImusCountAsAbsentUntilTheBusRecovers) {
  ImuRig rig(plantar::test::rest_profiles(), ib::kDefaultConfig);
  rig.run(300);
  rig.board->bus().set_bus_error(true);
  rig.run(1);
  EXPECT_EQ(rig.acq->reading(0).status, ImuStatus::kSpiError);
  rig.run(2);
  EXPECT_EQ(rig.acq->spi_error_count(), 3u * ib::kImuCount);
  EXPECT_EQ(rig.acq->present_mask(), 0u);  // 3 in a row: absent
  rig.board->bus().set_bus_error(false);
  rig.run(500);
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    EXPECT_EQ(rig.acq->reading(k).status, ImuStatus::kOk) << k;
    EXPECT_LT(rig.inclination_error(k), 0.5 * kDeg);
  }
}

TEST(Acquisition, AnImpactSaturatesOnlyWhileItLasts) {
  std::vector<ps::MotionProfile> p = plantar::test::rest_profiles();
  p[6].impacts.push_back({0.5, 0.02, Eigen::Vector3d(0, 0, 25.0)});
  ImuRig rig(p, ib::kDefaultConfig);
  int saturated = 0;
  rig.run(700, [&](double) { saturated += rig.acq->reading(6).status == ImuStatus::kSaturated; });
  EXPECT_GT(saturated, 5);
  EXPECT_LT(saturated, 20);
  EXPECT_EQ(rig.acq->reading(6).status, ImuStatus::kOk);
  EXPECT_LT(rig.inclination_error(6), 0.5 * kDeg);
}

TEST(Acquisition, ApplyKeepsOrientationAcrossModesAndBiasAcrossRanges) {
  ImuRig rig(plantar::test::rest_profiles(), ib::kDefaultConfig);
  rig.run(400);
  const auto q = rig.acq->quaternion(5);
  const ib::ChannelDiagnostics before = rig.acq->diagnostics(5);
  ib::ImuBoardConfig c = ib::kDefaultConfig;
  c.filter_mode = ib::FilterMode::kRobust;
  c.gyro_range = 1;  // ±500 °/s: 4 x the counts per °/s
  ASSERT_TRUE(rig.acq->apply(c));
  const auto q_after = rig.acq->quaternion(5);
  EXPECT_NEAR(q_after.w, q.w, 1e-7);
  EXPECT_NEAR(q_after.x, q.x, 1e-7);
  EXPECT_EQ(rig.board->imu(5).register_value(0x1B), 1 << 3);
  for (int axis = 0; axis < 3; ++axis) {  // same °/s, counts scaled by 65.5 / 16.4
    EXPECT_NEAR(rig.acq->diagnostics(5).gyro_bias_q8[axis], before.gyro_bias_q8[axis] * 65.5 / 16.4,
                1.0);
  }
  rig.run(500);
  EXPECT_EQ(rig.acq->reading(5).status, ImuStatus::kOk);
  EXPECT_LT(rig.inclination_error(5), 0.5 * kDeg);
  c.sample_rate_Hz = 20;  // below the range
  EXPECT_FALSE(rig.acq->apply(c));
  EXPECT_EQ(rig.acq->config().gyro_range, 1);
}
