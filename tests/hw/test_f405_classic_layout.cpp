// The STM32F405 (bxCAN, classic CAN only) as a classic-bus variant (issue 28, item 4): which
// layout keeps a 1 Mbit/s classic bus at or below the 50 % budget, from the bus-load tool
// (can_defs/bus_load.hpp, worst-case stuffing), checked against hand arithmetic. Documented in
// docs/g474_port.md ("The F405 classic layout").
#include <gtest/gtest.h>

#include "plantar/can/bus_layout.hpp"
#include "plantar/can/bus_load.hpp"
#include "plantar/can/messages.hpp"

namespace {

namespace can = plantar::can;

// Per-node commands (JointCommandGroup is 32 bytes, FD only) and the node's periodic messages.
constexpr can::LoadEntry kOneDriver[] = {
    {&can::MotorCommand::kInfo, 1}, {&can::MotorFeedback::kInfo, 1}, {&can::MotorStatus::kInfo, 1},
    {&can::Heartbeat::kInfo, 1},    {&can::TimeSync::kInfo, 1},
};
constexpr can::LoadEntry kTwoDrivers[] = {
    {&can::MotorCommand::kInfo, 2}, {&can::MotorFeedback::kInfo, 2}, {&can::MotorStatus::kInfo, 2},
    {&can::Heartbeat::kInfo, 2},    {&can::TimeSync::kInfo, 1},
};

TEST(F405ClassicLayout, TheRatesAreTheDbcs) {
  // The arithmetic below assumes these cycle times (ms); a DBC change must revisit the layout.
  EXPECT_EQ(can::MotorCommand::kInfo.cycle_time_ms, 1u);
  EXPECT_EQ(can::MotorFeedback::kInfo.cycle_time_ms, 1u);
  EXPECT_EQ(can::MotorStatus::kInfo.cycle_time_ms, 10u);
  EXPECT_EQ(can::Heartbeat::kInfo.cycle_time_ms, 100u);
  EXPECT_EQ(can::TimeSync::kInfo.cycle_time_ms, 100u);
  for (const can::LoadEntry& e : kTwoDrivers) {
    EXPECT_TRUE(can::fits_classic(*e.message)) << e.message->name;
  }
  EXPECT_FALSE(can::fits_classic(can::JointCommandGroup::kInfo));
  EXPECT_FALSE(can::fits_classic(can::BootData::kInfo)) << "the F405 updates with BootDataClassic";
}

TEST(F405ClassicLayout, OneDriverPerClassicBusFitsTwoDoNot) {
  // 8-byte classic frames: 135 bits each. One driver: 1000 commands + 1000 feedback + 100 status
  // + 10 heartbeats + 10 time syncs per second = 2120 frames -> 286 200 bit/s of 1 Mbit/s.
  const double one = can::bus_load(kOneDriver, can::kClassic1M);
  EXPECT_NEAR(one, 2120.0 * 135.0 / 1e6, 1e-9);
  EXPECT_LE(one, can::layout::kMaxBusLoad);
  // Two drivers: 2 x 2110 + 10 = 4230 frames -> 57.1 %: over the budget.
  const double two = can::bus_load(kTwoDrivers, can::kClassic1M);
  EXPECT_NEAR(two, 4230.0 * 135.0 / 1e6, 1e-9);
  EXPECT_GT(two, can::layout::kMaxBusLoad);
}

TEST(F405ClassicLayout, HalfRateWouldFitThreeDriversButNeedsAnApplicationChange) {
  // At 500 Hz commands and feedback (the DBC's 1 ms cycle halved; the application sends
  // feedback at the DBC cycle today) three drivers take 3 x (500 + 500 + 100 + 10) + 10 = 3340
  // frames -> 45.1 %, four 59.9 %. Hand arithmetic only: no layout in the tree uses it.
  EXPECT_LE(3340.0 * 135.0 / 1e6, can::layout::kMaxBusLoad);
  EXPECT_GT((4 * 1110.0 + 10.0) * 135.0 / 1e6, can::layout::kMaxBusLoad);
}

}  // namespace
