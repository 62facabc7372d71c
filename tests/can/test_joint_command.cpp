// The host's impedance group command (host/can joint_command.hpp): the encoded frame against
// bytes computed by hand from the DBC, saturation to the DBC's ranges (counted), refusal of
// non-finite values and negative gains (naming the signal, the message left unchanged), and
// the drive's slot accessor reading back what the host wrote.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <plantar/can/joint_command.hpp>

namespace plantar::can {
namespace {

using Targets = std::array<std::optional<JointImpedanceTarget>, kJointGroupSlots>;

TEST(ImpedanceGroup, EncodedFrameMatchesHandComputedBytes) {
  Targets targets{};
  targets[0] = JointImpedanceTarget{0.5, 1.0, -20.0, 150.0, 2.4};
  targets[5] = JointImpedanceTarget{0.0, 0.0, 0.0, 2000.0, 100.0};
  JointCommandGroup g{};
  const ImpedanceGroupResult r = make_impedance_group(targets, g);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.clamped_fields, 0U);
  g.alive_counter = 5;
  Frame frame{};
  ASSERT_TRUE(encode(g, frame, 1).ok());
  EXPECT_EQ(frame.id, 0x081U);
  EXPECT_EQ(frame.length, 48);
  EXPECT_TRUE(frame.fd);
  // byte 1: alive 5 | mode impedance 4 << 4 = 0x45
  // bits 16..31: j0 position 0.5 / 1e-4 = 5000 = 0x1388
  // bits 32..55: velocity 1.0 / 0.01 = 100 = 0x064 | torque -20 / 0.2 = -100 -> 12-bit 0xF9C
  //              << 12  = 0xF9C064
  // bits 256..276: j0 kp 150 / 0.5 = 300 = 0x12C | kd 2.4 / 0.2 = 12 << 12 = 0xC12C
  // bits 361..381: j5 kp 2000 / 0.5 = 4000 | kd 100 / 0.2 = 500 << 12 = 0x1F4FA0, at bit 1 of
  //                byte 45: 0x3E9F40
  // byte 0: CRC-8 SAE J1850 over 81 00 and bytes 1..47, by a separate bitwise implementation.
  // check_impedance_frame_canmatrix.py decodes these bytes with python3-canmatrix (independent
  // DBC reader) back to the targets.
  std::array<std::uint8_t, 48> expected{};
  expected[0] = 0x9B;
  expected[1] = 0x45;
  expected[2] = 0x88;
  expected[3] = 0x13;
  expected[4] = 0x64;
  expected[5] = 0xC0;
  expected[6] = 0xF9;
  expected[32] = 0x2C;
  expected[33] = 0xC1;
  expected[45] = 0x40;
  expected[46] = 0x9F;
  expected[47] = 0x3E;
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(frame.data[i], expected[i]) << "byte " << i;

  // The drive's side reads its slot back.
  JointCommandGroup received{};
  ASSERT_TRUE(decode(frame, received).ok());
  EXPECT_EQ(received.mode, Mode::kImpedance);
  const JointSlotCommand s0 = joint_slot(received, 0);
  EXPECT_NEAR(s0.position_rad, 0.5, 1e-6);
  EXPECT_NEAR(s0.velocity_rad_s, 1.0, 1e-6);
  EXPECT_NEAR(s0.torque_ff_Nm, -20.0, 1e-5);
  EXPECT_NEAR(s0.kp_Nm_per_rad, 150.0, 1e-5);
  EXPECT_NEAR(s0.kd_Nms_per_rad, 2.4, 1e-5);
  EXPECT_NEAR(joint_slot(received, 5).kd_Nms_per_rad, 100.0, 1e-5);
  EXPECT_EQ(joint_slot(received, 3).kp_Nm_per_rad, 0.0F);
}

TEST(ImpedanceGroup, ValuesBeyondTheDbcAreSaturatedAndCounted) {
  Targets targets{};
  targets[2] = JointImpedanceTarget{4.0, -30.0, 500.0, 2500.0, 150.0};  // all five beyond
  JointCommandGroup g{};
  const ImpedanceGroupResult r = make_impedance_group(targets, g);
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(r.clamped_fields, 5U);
  EXPECT_NEAR(g.j2_position_rad, 3.2767, 1e-6);
  EXPECT_NEAR(g.j2_velocity_rad_s, -20.48, 1e-5);
  EXPECT_NEAR(g.j2_torque_ff_Nm, 409.4, 1e-4);
  EXPECT_EQ(g.j2_kp_Nm_per_rad, 2000.0F);
  EXPECT_EQ(g.j2_kd_Nms_per_rad, 100.0F);
  Frame frame{};
  EXPECT_TRUE(encode(g, frame, 2).ok());  // saturated values encode
}

TEST(ImpedanceGroup, NonFiniteOrNegativeGainRefusesTheFrameNamingTheSignal) {
  JointCommandGroup g{};
  g.mode = Mode::kPosition;
  g.j0_position_rad = 0.25F;
  const JointCommandGroup before = g;
  struct Case {
    std::size_t slot;
    JointImpedanceTarget target;
    const char* signal;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Case cases[] = {
      {3, {0.0, 0.0, 0.0, 10.0, nan}, "j3_kd_Nms_per_rad"},
      {1, {std::numeric_limits<double>::infinity(), 0.0, 0.0, 10.0, 1.0}, "j1_position_rad"},
      {4, {0.0, 0.0, nan, 10.0, 1.0}, "j4_torque_ff_Nm"},
      {0, {0.0, 0.0, 0.0, -5.0, 1.0}, "j0_kp_Nm_per_rad"},
      {5, {0.0, 0.0, 0.0, 5.0, -0.2}, "j5_kd_Nms_per_rad"},
  };
  for (const Case& c : cases) {
    Targets targets{};
    targets[0] = JointImpedanceTarget{0.1, 0.0, 0.0, 10.0, 1.0};  // a good slot beside it
    targets[c.slot] = c.target;
    const ImpedanceGroupResult r = make_impedance_group(targets, g);
    EXPECT_EQ(r.status.error, Error::kOutOfRange) << c.signal;
    ASSERT_LT(r.status.signal, JointCommandGroup::kSignals.size());
    EXPECT_EQ(JointCommandGroup::kSignals[r.status.signal].name, c.signal);
    EXPECT_EQ(g.mode, Mode::kPosition) << c.signal;
    EXPECT_EQ(g.j0_position_rad, before.j0_position_rad) << c.signal;
  }
}

}  // namespace
}  // namespace plantar::can
