// IMU frames through the IMU board's CAN messages (ImuQuatA/B/C, can_defs/plantar.dbc): a frame of
// Q15 quaternions survives encode -> decode -> imu_frame_from_can exactly, statuses map to
// validity, and the estimator gives the same forces from either.
#include <gtest/gtest.h>

#include "plantar/can/messages.hpp"
#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/estimator.hpp"
#include "plantar/softfoot/imu_frame_can.hpp"

namespace {

using namespace plantar;

template <typename M>
M through_the_wire(const M& m) {
  can::Frame wire;
  EXPECT_TRUE(can::encode(m, wire, 33).ok());
  M out{};
  EXPECT_TRUE(can::decode(wire, out).ok());
  return out;
}

softfoot::ImuQuatMessages through_the_wire(const softfoot::ImuQuatMessages& m) {
  return {through_the_wire(m.a), through_the_wire(m.b), through_the_wire(m.c)};
}

TEST(ImuFrameCan, SimulatedFrameSurvivesTheBusAndGivesTheSameForces) {
  const sim::SoftFootSimulator sim(sim::load_softfoot_params(sim::default_softfoot_config_path()));
  const auto& m = sim.params().model;
  const auto eq = sim.solve({{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, 0.013},
                             {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, 0.013},
                             {m.pads[2].centre_m.x(), 0.009, 0.015}},
                            12.0);
  sim::SoftFootImuSimulator imus(sim.params(), 17, 0.8);
  imus.start_up(eq.angles());
  const softfoot::ImuFrame sent = imus.measure(eq.angles(), 3.0);
  const softfoot::ImuFrame received =
      softfoot::imu_frame_from_can(through_the_wire(softfoot::imu_messages_from_frame(sent)), 3.0);
  for (int i = 0; i < softfoot::kImuCount; ++i) {
    EXPECT_EQ(received.orientation[i].w, sent.orientation[i].w) << i;
    EXPECT_EQ(received.orientation[i].x, sent.orientation[i].x) << i;
    EXPECT_EQ(received.orientation[i].y, sent.orientation[i].y) << i;
    EXPECT_EQ(received.orientation[i].z, sent.orientation[i].z) << i;
    EXPECT_TRUE(received.valid[i]);
  }
  softfoot::SoftFootEstimator a(m), b(m);
  const auto ea = a.estimate(sent), eb = b.estimate(received);
  ASSERT_TRUE(ea.valid && eb.valid);
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    EXPECT_EQ(ea.forces.contact_N[k], eb.forces.contact_N[k]);
  }
}

TEST(ImuFrameCan, StatusOtherThanOkMakesTheImuInvalid) {
  softfoot::ImuFrame f = sim::SoftFootImuSimulator::ideal_frame(
      sim::load_softfoot_params(sim::default_softfoot_config_path()).model, {});
  auto msgs = softfoot::imu_messages_from_frame(f);
  msgs.b.imu7_status = can::ImuStatus::kSpiError;
  msgs.c.imu12_status = can::ImuStatus::kStale;
  const auto g = softfoot::imu_frame_from_can(through_the_wire(msgs), 0.0);
  for (int i = 0; i < softfoot::kImuCount; ++i) {
    EXPECT_EQ(g.valid[i], i != 7 && i != 12) << i;
  }
  // The identity (w = 1) is sent as the largest Q15 value and stays a unit quaternion to 1e-4.
  EXPECT_NEAR(g.orientation[0].w, 32767.0 / 32768.0, 1e-9);
  f.valid[4] = false;
  EXPECT_EQ(softfoot::imu_messages_from_frame(f).a.imu4_status, can::ImuStatus::kNotInitialised);
}

}  // namespace
