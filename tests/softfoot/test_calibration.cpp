// The SoftFoot mounting calibration's refusals and its store (issue 26), and seed 001's eq. 1 as
// written (W known): against the quasi-static simulator's postures and its 13 simulated IMUs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/calibration_store.hpp"
#include "plantar/softfoot/estimator.hpp"

namespace {

using namespace plantar;
using softfoot::CalibrationRefusal;
using softfoot::CalibrationRefused;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

const sim::SoftFootSimulator& simulator() {
  static const sim::SoftFootSimulator s(
      sim::load_softfoot_params(sim::default_softfoot_config_path()));
  return s;
}
const softfoot::SoftFootModel& model() { return simulator().params().model; }

// The experiment's terrain: heel and metacarpus on 13 mm posts, one under fascia phalanx i (0..5).
sim::Terrain terrain_under(int phalanx, double top_m) {
  const auto& m = model();
  return {{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, 0.013},
          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, 0.013},
          {m.pads[softfoot::kFirstFasciaPad + phalanx].centre_m.x(), 0.009, top_m}};
}

// The experiment's loaded posture: obstacle under phalanx 3 at 11 mm, 12 N.
const sim::SoftFootEquilibrium& loaded() {
  static const sim::SoftFootEquilibrium eq = simulator().solve(terrain_under(2, 0.011), 12.0);
  return eq;
}

std::vector<softfoot::ImuFrame> frames_at(sim::SoftFootImuSimulator& imus,
                                          const softfoot::BodyAngles& angles, int n) {
  std::vector<softfoot::ImuFrame> frames;
  for (int i = 0; i < n; ++i) frames.push_back(imus.measure(angles, i));
  return frames;
}

class Calibration : public ::testing::Test {
 protected:
  sim::SoftFootImuSimulator imus{simulator().params(), 11, 0.2};
  softfoot::BodyAngles unloaded = simulator().zero_load().angles();
  void SetUp() override { imus.start_up(unloaded); }
};

TEST_F(Calibration, UnloadedFootCalibratesWithinTheMountingTolerance) {
  softfoot::SoftFootEstimator estimator(model());
  estimator.calibrate(frames_at(imus, unloaded, 10), unloaded, 0.0);
  for (const double offset : estimator.mounting_offsets_rad()) {
    // mounting errors are within +-2 deg per axis (config/softfoot.toml): the sagittal part too
    EXPECT_LE(std::abs(offset), 2.5 * kDeg);
  }
}

TEST_F(Calibration, AMeasuredLoadIsRefusedWithItsReason) {
  softfoot::SoftFootEstimator estimator(model());
  try {
    estimator.calibrate(frames_at(imus, unloaded, 5), unloaded, 12.0);
    FAIL() << "not refused";
  } catch (const CalibrationRefused& e) {
    EXPECT_EQ(e.reason(), CalibrationRefusal::kLoaded);
    EXPECT_NE(std::string(e.what()).find("unloaded"), std::string::npos) << e.what();
  }
  for (const double offset : estimator.mounting_offsets_rad()) EXPECT_EQ(offset, 0.0);
}

TEST_F(Calibration, ALoadedPostureIsRefusedAsNotTheReference) {
  softfoot::SoftFootEstimator estimator(model());
  try {
    estimator.calibrate(frames_at(imus, loaded().angles(), 5), unloaded);  // no load measurement
    FAIL() << "not refused";
  } catch (const CalibrationRefused& e) {
    EXPECT_EQ(e.reason(), CalibrationRefusal::kNotReference) << e.what();
    EXPECT_GE(e.imu(), 0);
  }
}

TEST_F(Calibration, AMovingFootIsRefused) {
  std::vector<softfoot::ImuFrame> frames = frames_at(imus, unloaded, 4);
  softfoot::BodyAngles tilted = unloaded;
  for (double& a : tilted) a += 2.0 * kDeg;  // the whole foot pitched by 2 deg mid-calibration
  for (const auto& f : frames_at(imus, tilted, 4)) frames.push_back(f);
  softfoot::SoftFootEstimatorSettings strict;
  strict.max_calibration_spread_rad = 0.5 * kDeg;
  softfoot::SoftFootEstimator estimator(model(), strict);
  try {
    estimator.calibrate(frames, unloaded);
    FAIL() << "not refused";
  } catch (const CalibrationRefused& e) {
    EXPECT_EQ(e.reason(), CalibrationRefusal::kMoving) << e.what();
  }
  softfoot::SoftFootEstimator lenient(model());  // the default does not check the spread
  EXPECT_NO_THROW(lenient.calibrate(frames, unloaded));
}

TEST_F(Calibration, AStoredCalibrationMakesARestartEstimateAsBefore) {
  softfoot::SoftFootEstimator first(model());
  first.calibrate(frames_at(imus, unloaded, 10), unloaded);
  const auto path = (std::filesystem::temp_directory_path() / "plantar_softfoot_cal.toml").string();
  softfoot::save_mounting_calibration(path, first.mounting_offsets_rad());
  softfoot::SoftFootEstimator restarted(model());  // a new process: no unloaded foot needed
  restarted.set_mounting_offsets(softfoot::load_mounting_calibration(path));
  EXPECT_EQ(restarted.mounting_offsets_rad(), first.mounting_offsets_rad());  // %.17g round trip
  const softfoot::ImuFrame frame = imus.measure(loaded().angles(), 100);
  const auto a = first.estimate(frame), b = restarted.estimate(frame);
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_EQ(a.forces.contact_N, b.forces.contact_N);
}

TEST_F(Calibration, BadCalibrationFilesNameTheKey) {
  const auto path = (std::filesystem::temp_directory_path() / "plantar_softfoot_bad.toml").string();
  const auto message = [&](const std::string& text) {
    std::ofstream(path) << text;
    try {
      softfoot::load_mounting_calibration(path);
    } catch (const softfoot::CalibrationFileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = "format = \"plantar-softfoot-mounting-calibration\"\nversion = 1\n";
  EXPECT_NE(message(head + "offsets_rad = [0.0, 0.1]\n").find("offsets_rad"), std::string::npos);
  EXPECT_NE(message(head + "offsets_rad = [0,0,0,0,0,0,0,0,0,0,0,0,\"x\"]\n").find("element 12"),
            std::string::npos);
  EXPECT_NE(message("format = \"other\"\nversion = 1\n").find("'format'"), std::string::npos);
  EXPECT_NE(message("not toml [[[").find(path), std::string::npos);
  softfoot::SoftFootEstimator estimator(model());
  std::array<double, softfoot::kImuCount> far{};
  far[4] = 10 * kDeg;
  EXPECT_THROW(estimator.set_mounting_offsets(far), std::invalid_argument);
  EXPECT_EQ(estimator.mounting_offsets_rad()[4], 0.0);
}

// With W known the 36 balances over-determine the other 35 unknowns; on the simulator's exact
// posture (ideal IMUs) both forms give the simulator's forces.
TEST(KnownLoad, EquationOneAsWrittenRecoversTheSimulatorsForces) {
  softfoot::SoftFootEstimator estimator(model());
  const auto frame = sim::SoftFootImuSimulator::ideal_frame(model(), loaded().angles(), 0.3);
  const auto e = estimator.estimate_with_known_load(frame, loaded().load_N);
  ASSERT_TRUE(e.valid) << softfoot::status_name(e.status);
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    EXPECT_NEAR(e.forces.contact_N[k], loaded().pads[k].force_N, 1e-3) << k;
  }
  EXPECT_EQ(e.forces.load_N, loaded().load_N);
  EXPECT_LT(e.load_residual_N, 1e-3);
  EXPECT_FALSE(estimator.estimate_with_known_load(frame, NAN).valid);
}

// The simulator's off-centre contact (issue 26): each touching pad's force acts at its centre
// moved along its body's x axis, and the vertical forces still carry the load.
TEST(OffCentreContact, PadForcesActAtTheShiftedPointAndCarryTheLoad) {
  sim::SoftFootParams p = sim::load_softfoot_params(sim::default_softfoot_config_path());
  p.contact_offset_x_m.fill(0.003);
  const sim::SoftFootSimulator shifted(p);
  const auto& m = model();
  const sim::SoftFootEquilibrium eq = shifted.solve(terrain_under(2, 0.011), 12.0);
  double total = 0;
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    const softfoot::Vec2 expected = softfoot::world_point(
        eq.poses[m.pads[k].body], m.pads[k].centre_m + softfoot::Vec2{0.003, 0.0});
    EXPECT_NEAR((eq.pads[k].centre_m - expected).norm(), 0.0, 1e-12) << k;
    total += eq.pads[k].force_N;
  }
  EXPECT_NEAR(total, 12.0, 1e-6);  // vertical balance of the whole foot
  p.contact_offset_x_m[2] = 0.02;
  try {
    const sim::SoftFootSimulator bad(p);
    FAIL() << "accepted a 20 mm offset";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact_offset_x_m[2]"), std::string::npos) << e.what();
  }
}

// Pad friction: each pad's friction stays within mu f_n, and the foot's horizontal balance closes
// through the guide (its multiplier is computed apart from the pad forces).
TEST(PadFriction, FrictionIsBoundedAndBalancedByTheGuide) {
  sim::SoftFootParams p = sim::load_softfoot_params(sim::default_softfoot_config_path());
  p.pad_friction_coefficient = 1.0;
  const sim::SoftFootSimulator rough(p);
  const sim::SoftFootEquilibrium eq = rough.solve(terrain_under(1, 0.019), 12.0);
  double horizontal = eq.guide_force_x_N, largest = 0;
  for (const auto& pad : eq.pads) {
    EXPECT_LE(std::abs(pad.tangential_force_N), 1.0 * pad.force_N + 1e-9);
    horizontal += pad.tangential_force_N;
    largest = std::max(largest, std::abs(pad.tangential_force_N));
  }
  EXPECT_GT(largest, 0.1);  // friction really acts
  EXPECT_NEAR(horizontal, 0.0, 1e-6);
  p.pad_friction_coefficient = -0.1;
  try {
    const sim::SoftFootSimulator bad(p);
    FAIL() << "accepted mu < 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pad_friction_coefficient"), std::string::npos);
  }
}

// Joint friction: the foot still carries exactly its load, the posture keeps a memory of the
// loading path (it differs from the frictionless one), and a bad torque names its field.
TEST(JointFriction, TheLoadIsCarriedAndThePostureChanges) {
  sim::SoftFootParams p = sim::load_softfoot_params(sim::default_softfoot_config_path());
  p.joint_friction_torque_Nm = 0.005;
  const sim::SoftFootSimulator sticky(p);
  const sim::SoftFootEquilibrium eq = sticky.solve(terrain_under(2, 0.011), 12.0);
  double total = 0, moved = 0;
  for (const auto& pad : eq.pads) total += pad.force_N;
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    moved = std::max(moved, std::abs(eq.poses[b].angle_rad - loaded().poses[b].angle_rad));
  }
  EXPECT_NEAR(total, 12.0, 1e-6);
  EXPECT_GT(moved, 1e-3);  // > 0.06 deg somewhere
  p.joint_friction_torque_Nm = 2.0;
  try {
    const sim::SoftFootSimulator bad(p);
    FAIL() << "accepted 2 N m";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint_friction_torque_Nm"), std::string::npos);
  }
}

// IMUs in motion: without ringing or shock, the filters follow a slow posture change on their
// gyros and end where the foot ends (within the static measurement's accuracy).
TEST(Touchdown, WithoutRingingTheFramesEndOnTheNewPosture) {
  sim::SoftFootImuSimulator imus(simulator().params(), 5, 0.1);
  const softfoot::BodyAngles before = simulator().zero_load().angles(), after = loaded().angles();
  imus.start_up(before);
  sim::SoftFootTouchdown calm;
  calm.ringing_amplitude_rad = 0;
  calm.vertical_accel_peak_m_s2 = 0;
  calm.transition_s = 0.05;
  calm.measure_after_s = 0.3;
  const softfoot::ImuFrame moved = imus.measure_touchdown(before, after, 0, calm);
  const softfoot::ImuFrame still = imus.measure(after, 1);
  for (int i = 0; i < softfoot::kImuCount; ++i) {
    const double a = softfoot::imu_sagittal_angle(moved.orientation[i]).angle_rad;
    const double b = softfoot::imu_sagittal_angle(still.orientation[i]).angle_rad;
    EXPECT_NEAR(a, b, 0.3 * kDeg) << "IMU " << i;
  }
  sim::SoftFootTouchdown bad;
  bad.ringing_decay_s = -1;
  try {
    imus.measure_touchdown(before, after, 0, bad);
    FAIL() << "accepted a negative decay";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ringing_decay_s"), std::string::npos);
  }
}

}  // namespace
