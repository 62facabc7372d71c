// plantard's walking component (locomotion_bridge.hpp) on hand-made inputs: when it starts, its
// reactions to a lost trunk IMU and a lost drive, refused frames, and the drive-convention
// targets. Expected values follow from the documented rules, not from a run.
#include <gtest/gtest.h>

#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/plantard/locomotion_bridge.hpp"

namespace plantar::plantard {
namespace {

constexpr std::int64_t kMs = 1000000;

struct Rig {
  PlantardConfig cfg = load_config(PLANTAR_CONFIG_DIR "/plantard_twin.toml", true);
  LocomotionBridge bridge{*cfg.locomotion, cfg.nodes, 1e-3};
  // The twin's stance (drive convention): knee 1.18, hip pitch and ankle -0.59.
  std::array<LocomotionJointSample, 8> joints() const {
    std::array<LocomotionJointSample, 8> j{};
    for (int leg = 0; leg < 2; ++leg) {
      j[4 * leg + 1] = {-0.59, 0, true};
      j[4 * leg + 2] = {1.18, 0, true};
      j[4 * leg + 3] = {-0.59, 0, true};
      j[4 * leg] = {0, 0, true};
    }
    return j;
  }
  can::Frame imu_frame(double az = 9.81) {
    can::TrunkImu m{};
    m.alive_counter = counter.next();
    m.accel_z_mps2 = static_cast<float>(az);
    can::Frame f{};
    EXPECT_TRUE(can::encode(m, f, 40).ok());
    return f;
  }
  can::E2eCounter counter;
};

TEST(LocomotionBridge, StartsOnlyWithEveryDriveEnabledAndAFreshTrunkImu) {
  Rig r;
  auto j = r.joints();
  EXPECT_FALSE(r.bridge.tick(1 * kMs, j));  // no IMU sample yet
  r.bridge.on_trunk_imu(r.imu_frame(), 1 * kMs);
  j[5].enabled = false;
  EXPECT_FALSE(r.bridge.tick(2 * kMs, j));  // a drive not enabled
  j[5].enabled = true;
  EXPECT_TRUE(r.bridge.tick(3 * kMs, j));
  EXPECT_EQ(r.bridge.counters().phase, "stand");
  // The stand holds the measured posture: drive-convention targets equal the joints' angles.
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(r.bridge.targets()[k].position_rad, j[k].position_rad, 1e-12) << k;
    EXPECT_GT(r.bridge.targets()[k].kp_Nm_per_rad, 0.0);
  }
}

TEST(LocomotionBridge, ASilentTrunkImuOrALostDriveMakesItSafe) {
  for (const bool lose_imu : {true, false}) {
    Rig r;
    auto j = r.joints();
    r.bridge.on_trunk_imu(r.imu_frame(), 0);
    ASSERT_TRUE(r.bridge.tick(1 * kMs, j));
    std::int64_t t = 1 * kMs;
    for (int k = 0; k < 20; ++k) {  // 20 ms: the IMU's 10 ms timeout passes when it is silent
      t += kMs;
      if (!lose_imu) r.bridge.on_trunk_imu(r.imu_frame(), t);
      if (!lose_imu && k == 10) j[2].enabled = false;
      r.bridge.tick(t, j);
    }
    EXPECT_EQ(r.bridge.counters().phase, "safe");
    EXPECT_EQ(r.bridge.counters().safe_reason, lose_imu ? "trunk IMU lost" : "a drive was lost or disabled");
    for (const auto& target : r.bridge.targets()) {  // damped only
      EXPECT_EQ(target.kp_Nm_per_rad, 0.0);
      EXPECT_EQ(target.torque_ff_Nm, 0.0);
      EXPECT_GT(target.kd_Nms_per_rad, 0.0);
    }
  }
}

TEST(LocomotionBridge, RefusesACorruptedTrunkImuFrame) {
  Rig r;
  can::Frame f = r.imu_frame();
  f.data[3] ^= 0x10;  // past the CRC
  r.bridge.on_trunk_imu(f, 0);
  EXPECT_EQ(r.bridge.counters().imu_frames_refused, 1u);
  EXPECT_EQ(r.bridge.counters().imu_frames, 0u);
  EXPECT_FALSE(r.bridge.tick(1 * kMs, r.joints()));  // no sample taken
  EXPECT_TRUE(r.bridge.is_trunk_imu("feet", r.imu_frame()));
  EXPECT_FALSE(r.bridge.is_trunk_imu("left_leg", r.imu_frame()));
}

}  // namespace
}  // namespace plantar::plantard
