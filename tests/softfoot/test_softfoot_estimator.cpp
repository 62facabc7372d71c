// SoftFoot posture-to-force estimator (host/softfoot): on noiseless postures from the quasi-static
// simulator (an independent computation: constrained energy minimisation, forces as multipliers)
// it recovers every force; A is well conditioned on the experiment's postures and a singular
// posture is flagged; bad input is flagged with its reason, never NaN, the last estimate aged.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>

#include "plantar/common/softfoot_model.hpp"
#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/estimator.hpp"
#include "plantar/softfoot/statics.hpp"

namespace {

using namespace plantar;
using softfoot::EstimateStatus;

constexpr double kLoad_N = 12.0;
constexpr double kFixedTop_m = 0.013;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// One simulator for the whole file (its constructor solves the zero-load posture).
const sim::SoftFootSimulator& simulator() {
  static const sim::SoftFootSimulator s(
      sim::load_softfoot_params(sim::default_softfoot_config_path()));
  return s;
}

const softfoot::SoftFootModel& model() {
  return simulator().params().model;
}

sim::Terrain experiment_terrain(int phalanx, double top_m) {
  const auto& m = model();
  return {{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[phalanx].centre_m.x(), 0.009, top_m}};
}

softfoot::ImuFrame ideal_frame(const sim::SoftFootEquilibrium& eq, double time_s = 0) {
  return sim::SoftFootImuSimulator::ideal_frame(model(), eq.angles(), 0.4, time_s);
}

void expect_forces_match(const sim::SoftFootEquilibrium& eq, const softfoot::SoftFootEstimate& e,
                         double tol_N) {
  ASSERT_TRUE(e.valid) << softfoot::status_name(e.status);
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    EXPECT_NEAR(e.forces.contact_N[k], eq.pads[k].force_N, tol_N) << "pad " << k;
  }
  EXPECT_NEAR(e.forces.tendon_N, eq.tendon_tension_N, tol_N);
  EXPECT_NEAR(e.forces.load_N, eq.load_N, tol_N);
  EXPECT_NEAR(e.forces.guide_x_N, 0.0, tol_N);
  for (int i = 0; i < softfoot::kPinCount; ++i) {
    EXPECT_NEAR((e.forces.pin_N[i] - eq.pin_force_N[i]).norm(), 0.0, tol_N) << "pin " << i;
  }
  for (int i = 0; i < softfoot::kPairCount; ++i) {
    EXPECT_NEAR((e.forces.pair_N[i] - eq.pair_force_N[i]).norm(), 0.0, tol_N) << "pair " << i;
  }
}

TEST(SoftFootEstimator, RecoversTheSimulatedForcesOnNoiselessPostures) {
  softfoot::SoftFootEstimator est(model());
  for (const int phalanx : {1, 2, 3, 4, 5, 6}) {
    for (const double top : {0.007, 0.019}) {
      const auto eq = simulator().solve(experiment_terrain(phalanx, top), kLoad_N);
      const auto e = est.estimate(ideal_frame(eq));
      expect_forces_match(eq, e, 1e-6);
      EXPECT_EQ(e.forces.contact_phalanx, phalanx);
      EXPECT_LT(e.closure_correction_rad, 1e-9);  // the simulated posture closes
      const double pad_x = softfoot::world_point(e.forces.poses[model().pads[phalanx].body],
                                                 model().pads[phalanx].centre_m)
                               .x();
      EXPECT_NEAR(e.forces.fascia_cop_x_m, pad_x, 1e-6);
    }
  }
}

TEST(SoftFootEstimator, ZeroLoadPostureCarriesOnlyThePretension) {
  softfoot::SoftFootEstimator est(model());
  const auto eq = simulator().zero_load();
  const auto e = est.estimate(ideal_frame(eq));
  expect_forces_match(eq, e, 1e-7);
  EXPECT_NEAR(e.forces.load_N, 0.0, 1e-7);
  EXPECT_NEAR(e.forces.tendon_N, simulator().params().zero_load_tendon_tension_N, 1e-6);
}

TEST(SoftFootEstimator, OnAFlatFloorTheLoadSplitsEvenly) {
  softfoot::SoftFootEstimator est(model());
  const auto& m = model();
  const sim::Terrain flat{{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, kFixedTop_m},
                          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, kFixedTop_m}};
  const auto e = est.estimate(ideal_frame(simulator().solve(flat, kLoad_N)));
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.forces.contact_N[softfoot::kHeelPad], 0.5 * kLoad_N, 1e-6);
  EXPECT_NEAR(e.forces.contact_N[softfoot::kMetacarpusPad], 0.5 * kLoad_N, 1e-6);
}

// Closure refinement: angles that do not close are moved onto the loop, the smallest weighted
// change, and the forces then follow from a consistent posture.
TEST(SoftFootEstimator, RefinementClosesThePerturbedLoop) {
  softfoot::SoftFootEstimator est(model());
  const auto eq = simulator().solve(experiment_terrain(3, 0.015), kLoad_N);
  auto angles = eq.angles();
  angles[softfoot::kFascia1 + 2] += 0.5 * kDeg;
  const auto e = est.estimate(sim::SoftFootImuSimulator::ideal_frame(model(), angles));
  ASSERT_TRUE(e.valid);
  EXPECT_GT(e.closure_correction_rad, 1e-4);
  EXPECT_LT(e.closure_correction_rad, 0.5 * kDeg);
  EXPECT_LT(softfoot::closure_residual(model(), e.forces.poses).norm(), 1e-11);
}

TEST(SoftFootEstimator, ConditioningOnTheExperimentPostures) {
  softfoot::SoftFootEstimator est(model());
  double worst = 1;
  for (const int phalanx : {1, 3, 6}) {
    for (const double top : {0.007, 0.019}) {
      const auto e =
          est.estimate(ideal_frame(simulator().solve(experiment_terrain(phalanx, top), kLoad_N)));
      ASSERT_TRUE(e.valid);
      worst = std::min(worst, e.rcond);
    }
  }
  // Far above the rejection threshold: the estimate is not on the edge of singularity.
  EXPECT_GT(worst, 100 * softfoot::SoftFootEstimatorSettings{}.min_rcond);
}

// A singular posture: with the toe pointing down, the two toe pairs' rolling points line up
// vertically and the tip's vertical force acts on the toe like the tendon: A loses rank. Found by
// bisection on the sign of det A over the toe's angle.
TEST(SoftFootEstimator, IllConditionedPostureIsFlagged) {
  const auto refs = softfoot::moment_references(model());
  auto angles = simulator().zero_load().angles();
  softfoot::StaticsSystem sys;
  const auto det_at = [&](double toe_rad) {
    angles[softfoot::kToe1] = angles[softfoot::kToe2] = toe_rad;
    softfoot::assemble_statics(model(), softfoot::poses_from_angles(model(), angles), refs, 0.1,
                               sys);
    return Eigen::PartialPivLU<softfoot::StaticsMatrix>(sys.a).determinant();
  };
  double lo = -150 * kDeg, hi = -30 * kDeg;
  ASSERT_LT(det_at(lo) * det_at(hi), 0.0) << "no sign change of det A";
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (det_at(mid) * det_at(lo) < 0 ? hi : lo) = mid;
  }
  det_at(0.5 * (lo + hi));
  softfoot::SoftFootEstimator est(model());
  const auto good = est.estimate(ideal_frame(simulator().zero_load(), 1.0));
  ASSERT_TRUE(good.valid);
  const auto e = est.estimate(sim::SoftFootImuSimulator::ideal_frame(model(), angles, 0.4, 1.25));
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.status, EstimateStatus::kIllConditioned);
  EXPECT_LT(e.rcond, softfoot::SoftFootEstimatorSettings{}.min_rcond);
  EXPECT_TRUE(e.has_forces);
  EXPECT_EQ(e.forces.tendon_N, good.forces.tendon_N);  // the last valid estimate, kept
  EXPECT_DOUBLE_EQ(e.age_s, 0.25);
}

class BadInput : public testing::Test {
 protected:
  void SetUp() override {
    eq_ = simulator().solve(experiment_terrain(2, 0.011), kLoad_N);
    good_ = est_.estimate(ideal_frame(eq_, 10.0));
    ASSERT_TRUE(good_.valid);
  }
  void expect_rejected(softfoot::ImuFrame frame, EstimateStatus status, int imu) {
    frame.time_s = 10.5;
    const auto e = est_.estimate(frame);
    EXPECT_FALSE(e.valid);
    EXPECT_EQ(e.status, status) << softfoot::status_name(e.status);
    EXPECT_EQ(e.bad_imu, imu);
    EXPECT_TRUE(e.has_forces);
    EXPECT_NEAR(e.age_s, 0.5, 1e-12);
    for (int k = 0; k < softfoot::kPadCount; ++k) {
      EXPECT_EQ(e.forces.contact_N[k], good_.forces.contact_N[k]);
    }
  }
  softfoot::SoftFootEstimator est_{model()};
  sim::SoftFootEquilibrium eq_;
  softfoot::SoftFootEstimate good_;
};

TEST_F(BadInput, MissingImu) {
  auto f = ideal_frame(eq_);
  f.valid[5] = false;
  expect_rejected(f, EstimateStatus::kImuMissing, 5);
}

TEST_F(BadInput, NonFiniteQuaternion) {
  auto f = ideal_frame(eq_);
  f.orientation[11].x = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(f, EstimateStatus::kImuInvalid, 11);
}

TEST_F(BadInput, QuaternionFarFromUnit) {
  auto f = ideal_frame(eq_);
  f.orientation[0] = {1.1, 0.0, 0.0, 0.0};
  expect_rejected(f, EstimateStatus::kImuInvalid, 0);
  f.orientation[0] = {0.0, 0.0, 0.0, 0.0};
  expect_rejected(f, EstimateStatus::kImuInvalid, 0);
}

TEST_F(BadInput, ImuRolledOutOfThePlane) {
  auto f = ideal_frame(eq_);
  f.orientation[7] =
      f.orientation[7] * Quaterniond::from_axis_angle(Eigen::Vector3d::UnitX(), 60 * kDeg);
  expect_rejected(f, EstimateStatus::kImuOutOfPlane, 7);
}

TEST_F(BadInput, AnglesThatCannotCloseTheLoop) {
  auto angles = eq_.angles();
  angles[softfoot::kFrontArch] += 40 * kDeg;
  expect_rejected(sim::SoftFootImuSimulator::ideal_frame(model(), angles),
                  EstimateStatus::kClosureFailed, -1);
}

TEST_F(BadInput, AgeGrowsUntilTheNextValidSample) {
  auto f = ideal_frame(eq_, 11.0);
  f.valid[3] = false;
  const auto a = est_.estimate(f);
  f.time_s = 12.0;
  const auto b = est_.estimate(f);
  EXPECT_DOUBLE_EQ(a.age_s, 1.0);
  EXPECT_DOUBLE_EQ(b.age_s, 2.0);
  EXPECT_EQ(a.samples_since_valid, 1u);
  EXPECT_EQ(b.samples_since_valid, 2u);
  const auto c = est_.estimate(ideal_frame(eq_, 12.5));
  EXPECT_TRUE(c.valid);
  EXPECT_EQ(c.age_s, 0.0);
  EXPECT_EQ(c.samples_since_valid, 0u);
}

TEST(SoftFootEstimator, BeforeAnyValidSampleThereAreNoForces) {
  softfoot::SoftFootEstimator est(model());
  softfoot::ImuFrame f{};
  const auto e = est.estimate(f);  // every IMU invalid
  EXPECT_FALSE(e.valid);
  EXPECT_FALSE(e.has_forces);
  EXPECT_EQ(e.age_s, 0.0);
  for (const double c : e.forces.contact_N) {
    EXPECT_EQ(c, 0.0);
  }
}

// Random quaternions: whatever the status, nothing non-finite comes out.
TEST(SoftFootEstimator, GarbageNeverYieldsNaN) {
  softfoot::SoftFootEstimator est(model());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> small(-0.3, 0.3);
  const auto base = simulator().zero_load().angles();
  int valid = 0;
  for (int trial = 0; trial < 300; ++trial) {
    softfoot::ImuFrame f;
    if (trial % 2 == 0) {
      for (auto& q : f.orientation) {
        q = Quaterniond{n(rng), n(rng), n(rng), n(rng)}.normalized();
      }
      f.valid.fill(true);
    } else {  // plausible but random postures
      auto a = base;
      for (double& x : a) {
        x += small(rng);
      }
      f = sim::SoftFootImuSimulator::ideal_frame(model(), a);
    }
    const auto e = est.estimate(f);
    valid += e.valid ? 1 : 0;
    for (const double c : e.forces.contact_N) {
      ASSERT_TRUE(std::isfinite(c));
    }
    ASSERT_TRUE(std::isfinite(e.forces.tendon_N) && std::isfinite(e.forces.load_N));
    ASSERT_TRUE(std::isfinite(e.age_s) && std::isfinite(e.rcond));
  }
  EXPECT_GT(valid, 0);
}

// Mounting errors of the real IMUs are removed by calibrating at the unloaded posture; the
// remaining error is second order in the mounting error (out-of-plane components).
TEST(SoftFootEstimator, CalibrationRemovesMountingErrors) {
  auto params = simulator().params();
  params.imu.accel_noise_ug_per_sqrtHz = 0;
  params.imu.gyro_noise_deg_s_per_sqrtHz = 0;
  params.imu.gyro_bias_max_deg_s = 0;
  sim::SoftFootImuSimulator imus(params, 21, 1.1);
  const auto zero = simulator().zero_load();
  imus.start_up(zero.angles());
  const std::vector<softfoot::ImuFrame> cal{imus.measure(zero.angles(), 0)};
  softfoot::SoftFootEstimator raw(model()), calibrated(model());
  calibrated.calibrate(cal, zero.angles());
  const auto eq = simulator().solve(experiment_terrain(4, 0.015), kLoad_N);
  const auto frame = imus.measure(eq.angles(), 1);
  const auto r = raw.estimate(frame), c = calibrated.estimate(frame);
  ASSERT_TRUE(c.valid);
  const double true_f = eq.pads[4].force_N;
  EXPECT_NEAR(c.forces.contact_N[4], true_f, 0.05 * true_f);
  EXPECT_NEAR(c.forces.load_N, kLoad_N, 0.05 * kLoad_N);
  EXPECT_EQ(c.forces.contact_phalanx, 4);
  // Uncalibrated, 2° mounting errors swamp the estimate.
  EXPECT_FALSE(r.valid && std::abs(r.forces.load_N - kLoad_N) < 0.05 * kLoad_N);
}

TEST(SoftFootEstimator, CalibrationNeedsUsableFrames) {
  softfoot::SoftFootEstimator est(model());
  softfoot::ImuFrame f{};
  EXPECT_THROW(est.calibrate(std::vector<softfoot::ImuFrame>{f}, {}), std::invalid_argument);
  EXPECT_THROW(est.calibrate(std::vector<softfoot::ImuFrame>{}, {}), std::invalid_argument);
  softfoot::BodyAngles nan_reference{};
  nan_reference[3] = std::nan("");
  const auto good = sim::SoftFootImuSimulator::ideal_frame(model(), {});
  EXPECT_THROW(est.calibrate(std::vector<softfoot::ImuFrame>{good}, nan_reference),
               std::invalid_argument);
  for (const double o : est.mounting_offsets_rad()) {
    EXPECT_EQ(o, 0.0);
  }
}

}  // namespace
