// Bus-load budget from the DBC's cycle times with worst-case bit stuffing. The frame lengths
// below were counted by hand from ISO 11898-1 (see can_defs/include/plantar/can/bus_load.hpp
// and can_defs/README.md); the message rates come from the test's own parse of the DBC.
#include <cstdio>

#include <gtest/gtest.h>
#include <plantar/can/bus_layout.hpp>

#include "dbc_test_parser.hpp"

namespace plantar::can {
namespace {

TEST(BusLoad, ClassicFrameBitsByHand) {
  EXPECT_EQ(classic_frame_bits(8), 135U);  // 64 + 47 + floor(97/4) = 24
  EXPECT_EQ(classic_frame_bits(3), 85U);   // 24 + 47 + floor(57/4) = 14
  EXPECT_EQ(classic_frame_bits(0), 55U);   // 47 + floor(33/4) = 8
}

TEST(BusLoad, FdFrameBitsByHand) {
  // nominal: 17 arbitration + 4 stuff + 13 tail = 34 for every length.
  // 8 bytes: 69 (ESI, DLC, data) + 17 stuff + 4 stuff count + 17 CRC + 6 fixed = 113
  EXPECT_EQ(fd_frame_bits(8).nominal_bits, 34U);
  EXPECT_EQ(fd_frame_bits(8).data_bits, 113U);
  // 32 bytes: 261 + 65 + 4 + 21 + 7 = 358; 48: 389 + 97 + 32 = 518; 64: 517 + 129 + 32 = 678
  EXPECT_EQ(fd_frame_bits(32).data_bits, 358U);
  EXPECT_EQ(fd_frame_bits(48).data_bits, 518U);
  EXPECT_EQ(fd_frame_bits(64).data_bits, 678U);
}

// Frame time in microseconds from the hand-counted bit numbers above.
double hand_fd_us(int length) {
  const double data_bits = length <= 8 ? 113 : (length == 32 ? 358 : 518);
  return 34.0 / 1.0 + data_bits / 5.0;
}

double rate_hz(const char* message) {
  static const auto dbc = test::parse_dbc_for_test(PLANTAR_CAN_DBC_PATH);
  return 1000.0 / std::stod(dbc.at(message).attributes.at("GenMsgCycleTime"));
}

TEST(BusLoad, ChosenLayoutFromDbcCycleTimes) {
  // Leg bus: 1 group command + 6 x (feedback, status, heartbeat) + time sync.
  const double leg =
      (rate_hz("JointCommandGroup") * hand_fd_us(32) +
       6 * (rate_hz("MotorFeedback") + rate_hz("MotorStatus") + rate_hz("Heartbeat")) *
           hand_fd_us(8) +
       rate_hz("TimeSync") * hand_fd_us(8)) /
      1e6;
  const double foot =
      (2 * rate_hz("ImuQuatA") * hand_fd_us(48) + 2 * rate_hz("ImuQuatB") * hand_fd_us(48) +
       2 * rate_hz("ImuQuatC") * hand_fd_us(32) +
       2 * (rate_hz("ImuBoardStatus") + rate_hz("Heartbeat")) * hand_fd_us(8) +
       rate_hz("TimeSync") * hand_fd_us(8)) /
      1e6;
  EXPECT_NEAR(bus_load(layout::kLegBus, kFd1M5M), leg, 1e-9);
  EXPECT_NEAR(bus_load(layout::kFootBus, kFd1M5M), foot, 1e-9);
  EXPECT_LE(leg, 0.5);
  EXPECT_LE(foot, 0.5);
}

TEST(BusLoad, ClassicCanCannotCarryTheRobot) {
  const double classic_leg = (6 *
                                  (rate_hz("MotorCommand") + rate_hz("MotorFeedback") +
                                   rate_hz("MotorStatus") + rate_hz("Heartbeat")) *
                                  135.0 +
                              rate_hz("TimeSync") * 135.0) /
                             1e6;
  EXPECT_NEAR(bus_load(layout::kLegBusPerNodeCommands, kClassic1M), classic_leg, 1e-9);
  EXPECT_GT(classic_leg, 1.0);
  EXPECT_GT(bus_load(layout::kFootBus, kClassic1M), 1.0);
  EXPECT_FALSE(fits_classic(ImuQuatA::kInfo));
}

TEST(BusLoad, AlternativesExceedTheBudgetOnFd) {
  EXPECT_GT(bus_load(layout::kLegBusPerNodeCommands, kFd1M5M), 0.5);
  EXPECT_GT(bus_load(layout::kLegBusWithImuBoard, kFd1M5M), 0.5);
}

TEST(BusLoad, PrintTable) {
  struct Row {
    const char* name;
    double classic;
    double fd;
  };
  const Row rows[] = {
      {"leg bus, JointCommandGroup (chosen, x2)", bus_load(layout::kLegBus, kClassic1M),
       bus_load(layout::kLegBus, kFd1M5M)},
      {"foot bus, 2 IMU boards (chosen, x1)", bus_load(layout::kFootBus, kClassic1M),
       bus_load(layout::kFootBus, kFd1M5M)},
      {"leg bus, per-node MotorCommand", bus_load(layout::kLegBusPerNodeCommands, kClassic1M),
       bus_load(layout::kLegBusPerNodeCommands, kFd1M5M)},
      {"leg bus + its IMU board (2 buses)", bus_load(layout::kLegBusWithImuBoard, kClassic1M),
       bus_load(layout::kLegBusWithImuBoard, kFd1M5M)},
  };
  std::printf("%-42s %16s %16s\n", "layout", "classic 1 Mbit/s", "FD 1/5 Mbit/s");
  for (const Row& r : rows)
    std::printf("%-42s %15.1f%% %15.1f%%\n", r.name, 100 * r.classic, 100 * r.fd);
}

}  // namespace
}  // namespace plantar::can
