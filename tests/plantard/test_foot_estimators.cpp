// plantard's scheduling of the estimators (foot_contact.hpp, foot_sole.hpp), against the same
// estimators driven directly (a second path to the same numbers) and the simulator's truth:
//  - FootContactTracker: a cycle's ImuQuatA/B/C make one frame, a cycle with a lost or foreign
//    frame makes none; calibration on the unloaded foot, then estimates at rate_hz equal to a
//    directly calibrated SoftFootEstimator's and close to the simulated equilibrium; an invalid
//    IMU during the calibration restarts it;
//  - SoleTracker: the estimates of a stance equal PoseEstimator's on the same targets, a
//    reference in the air ends the stance, a target the sole cannot carry is an invalid estimate
//    with the reason and leaves the next step unaffected.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "plantar/plantard/foot_contact.hpp"
#include "plantar/plantard/foot_sole.hpp"
#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/imu_frame_can.hpp"
#include "plantar/sole/mesh.hpp"

namespace {

using namespace plantar;
using plantard::FootContactTracker;
using plantard::FootPhase;

constexpr double kCycle_s = 0.002;  // the board's quaternion period (DBC ImuQuatA: 500 Hz)

struct FootRig {
  sim::SoftFootParams params = sim::load_softfoot_params(sim::default_softfoot_config_path());
  softfoot::SoftFootConfig config =
      softfoot::load_softfoot_config(sim::default_softfoot_config_path());
  sim::SoftFootSimulator simulator{params};
  plantard::SoftFootSchedule schedule{{}, 100, 0.5, 1.0, {}};
  std::uint8_t counter = 0;

  // A board cycle: the three messages with one alive counter.
  softfoot::ImuQuatMessages cycle_of(const softfoot::ImuFrame& frame) {
    softfoot::ImuQuatMessages m = softfoot::imu_messages_from_frame(frame);
    m.a.alive_counter = m.b.alive_counter = m.c.alive_counter = counter;
    counter = static_cast<std::uint8_t>((counter + 1) & 0xF);
    return m;
  }
  std::optional<softfoot::SoftFootEstimate> feed(FootContactTracker& t,
                                                 const softfoot::ImuQuatMessages& m,
                                                 double time_s) {
    t.on_message(m.a, time_s);
    t.on_message(m.b, time_s);
    return t.on_message(m.c, time_s);
  }
  sim::Terrain terrain() const {
    const auto& pads = params.model.pads;
    return {{pads[softfoot::kHeelPad].centre_m.x(), 0.015, 0.013},
            {pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, 0.013},
            {pads[softfoot::kFirstFasciaPad + 2].centre_m.x(), 0.009, 0.015}};
  }
};

TEST(FootContactTracker, CalibratesOnTheUnloadedFootThenEstimatesAtItsRate) {
  FootRig rig;
  FootContactTracker tracker(rig.config, rig.schedule);
  sim::SoftFootImuSimulator imus(rig.params, 7, 0.3);
  const softfoot::BodyAngles unloaded = rig.simulator.zero_load().angles();
  imus.start_up(unloaded);
  const softfoot::ImuFrame rest = imus.measure(unloaded, 0);
  // Settle (0.5 s) and calibration (1 s) at 500 Hz: the frames a direct calibration would use.
  std::vector<softfoot::ImuFrame> used;
  double t = 0;
  for (; tracker.phase() != FootPhase::kEstimating && t < 3; t += kCycle_s) {
    EXPECT_FALSE(rig.feed(tracker, rig.cycle_of(rest), t));
    if (t >= 0.5 - 1e-9)
      used.push_back(softfoot::imu_frame_from_can(softfoot::imu_messages_from_frame(rest), t));
  }
  ASSERT_EQ(tracker.phase(), FootPhase::kEstimating) << tracker.calibration_note();
  EXPECT_NEAR(t, 1.5, 2 * kCycle_s);
  softfoot::SoftFootEstimator direct(rig.config.model);
  direct.calibrate(used, rig.config.unloaded_angles_rad);

  const sim::SoftFootEquilibrium eq = rig.simulator.solve(rig.terrain(), 12.0);
  const softfoot::ImuFrame loaded = imus.measure(eq.angles(), t);
  int estimates = 0;
  const double start = t;
  for (; t < start + 1.0 - 1e-9; t += kCycle_s) {
    const auto e = rig.feed(tracker, rig.cycle_of(loaded), t);
    if (!e) continue;
    ++estimates;
    const softfoot::SoftFootEstimate d =
        direct.estimate(softfoot::imu_frame_from_can(softfoot::imu_messages_from_frame(loaded), t));
    ASSERT_TRUE(e->valid) << softfoot::status_name(e->status);
    EXPECT_EQ(e->forces.contact_N, d.forces.contact_N);
    // One noisy static measurement: the load to 1 % (softfoot-table3's mean |e_T| is 0.97 %),
    // every pad to 0.3 N (2.5 % of W; the bound of vcan.daemon_end_to_end, where the board's
    // filters average).
    EXPECT_NEAR(e->forces.load_N, 12.0, 0.12);
    for (int k = 0; k < softfoot::kPadCount; ++k) {
      EXPECT_NEAR(e->forces.contact_N[k], eq.pads[k].force_N, 0.3) << "pad " << k;
    }
  }
  EXPECT_EQ(estimates, 100);  // rate_hz over 1 s of a 500 Hz stream
}

TEST(FootContactTracker, ASetWithALostOrForeignFrameIsDropped) {
  FootRig rig;
  rig.schedule.settle_s = 0;
  rig.schedule.calibration_s = 0.01;
  FootContactTracker tracker(rig.config, rig.schedule);
  const softfoot::ImuFrame rest =
      sim::SoftFootImuSimulator::ideal_frame(rig.config.model, rig.config.unloaded_angles_rad);
  double t = 0;
  for (; tracker.phase() != FootPhase::kEstimating; t += kCycle_s)
    rig.feed(tracker, rig.cycle_of(rest), t);
  t += 0.1;
  softfoot::ImuQuatMessages m = rig.cycle_of(rest);
  tracker.on_message(m.a, t);  // B lost
  EXPECT_FALSE(tracker.on_message(m.c, t));
  m = rig.cycle_of(rest);
  tracker.on_message(m.a, t);
  m.b.alive_counter =
      static_cast<std::uint8_t>((m.b.alive_counter + 1) & 0xF);  // another cycle's B
  tracker.on_message(m.b, t);
  EXPECT_FALSE(tracker.on_message(m.c, t));
  EXPECT_TRUE(rig.feed(tracker, rig.cycle_of(rest), t));  // a whole cycle again
}

TEST(FootContactTracker, AnInvalidImuRestartsTheCalibration) {
  FootRig rig;
  FootContactTracker tracker(rig.config, rig.schedule);
  softfoot::ImuFrame rest =
      sim::SoftFootImuSimulator::ideal_frame(rig.config.model, rig.config.unloaded_angles_rad);
  double t = 0;
  for (; t < 1.0; t += kCycle_s) rig.feed(tracker, rig.cycle_of(rest), t);
  EXPECT_EQ(tracker.phase(), FootPhase::kCalibrating);
  softfoot::ImuFrame broken = rest;
  broken.valid[6] = false;
  rig.feed(tracker, rig.cycle_of(broken), t);
  EXPECT_EQ(tracker.phase(), FootPhase::kWaiting);
  EXPECT_NE(tracker.calibration_note().find("waiting"), std::string::npos);
  const double restart = t + kCycle_s;
  for (t = restart; tracker.phase() != FootPhase::kEstimating && t < restart + 3; t += kCycle_s) {
    rig.feed(tracker, rig.cycle_of(rest), t);
  }
  EXPECT_NEAR(t - restart, 1.5, 2 * kCycle_s);  // settle + calibration again, from the restart
}

std::shared_ptr<const sole::CondensedSole> foam() {
  static const auto s = std::make_shared<const sole::CondensedSole>(
      sole::CondensedSole::compute(sole::make_box_mesh({}), sole::IsotropicMaterial{0.24e6, 0.31}));
  return s;
}

plantard::StanceInput stance(double load_N, double zmp_x_m, double time_s) {
  plantard::StanceInput in;
  in.in_stance = true;
  in.target.force_N = {0.05 * load_N, 0.0, load_N};
  in.target.zmp_m = {zmp_x_m, 0.0};
  in.time_s = time_s;
  return in;
}

TEST(SoleTracker, StepsEqualThePoseEstimatorsAtMostAtItsRate) {
  const Eigen::Vector3d ankle(0, 0, 0.09);
  plantard::SoleTracker tracker(foam(), 0.8, ankle, {}, {}, 200);
  sole::PoseEstimator direct(*foam(), 0.8, ankle);
  direct.begin_stance(Eigen::Vector2d::Zero(), 0);
  int published = 0;
  for (int k = 0; k < 20; ++k) {
    const double t = 0.001 * k;  // references at 1 kHz, the tracker at 200 Hz: every 5th
    const plantard::StanceInput in = stance(150 + 5 * k, -0.03 + 0.003 * k, t);
    tracker.set_reference(in);
    const auto out = tracker.step(t);
    if (!out) continue;
    ++published;
    const sole::PoseSolution& d = direct.step(in.target);
    ASSERT_TRUE(out->valid) << out->reason;
    EXPECT_EQ(out->solution.ankle_position_m, d.ankle_position_m);
    EXPECT_NEAR(out->solution.total_force_N.z(), in.target.force_N.z(),
                1e-6 * in.target.force_N.z());
    EXPECT_LT(out->solution.ankle_position_m.z(), 0.09);  // the foam gives way under the load
  }
  EXPECT_EQ(published, 4);
  EXPECT_TRUE(tracker.step(1.0)) << "the newest reference (k = 19) once it is due";
  EXPECT_FALSE(tracker.step(2.0)) << "no new reference, no estimate";
}

TEST(SoleTracker, AirEndsTheStanceAndABadTargetIsReportedNotFatal) {
  plantard::SoleTracker tracker(foam(), 0.8, {0, 0, 0.09}, {}, {}, 1000);
  tracker.set_reference(stance(200, 0, 0));
  ASSERT_TRUE(tracker.step(0)->valid);
  plantard::StanceInput air;
  tracker.set_reference(air);
  EXPECT_FALSE(tracker.step(0.01));
  plantard::StanceInput sideways = stance(200, 0, 0.02);
  sideways.target.force_N.x() = 500;  // far outside the friction cone
  tracker.set_reference(sideways);
  const auto bad = tracker.step(0.02);
  ASSERT_TRUE(bad);
  EXPECT_FALSE(bad->valid);
  EXPECT_FALSE(bad->reason.empty());
  tracker.set_reference(stance(200, 0.01, 0.03));
  const auto good = tracker.step(0.03);
  ASSERT_TRUE(good);
  EXPECT_TRUE(good->valid) << good->reason;
}

}  // namespace
