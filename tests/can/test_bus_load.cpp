// Bus-load budget from the DBC's cycle times with worst-case bit stuffing. The frame lengths
// below were counted by hand from ISO 11898-1 (see can_defs/include/plantar/can/bus_load.hpp
// and can_defs/README.md); the message rates come from the test's own parse of the DBC.
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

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

// Leg bus: 1 group command (48 bytes: impedance gains) + n x (feedback, status, heartbeat) +
// time sync, at a data rate of data_Mbps.
double hand_leg_load(int drivers, double data_Mbps = 5.0) {
  const double group_us = 34.0 + 518.0 / data_Mbps;
  const double short_us = 34.0 + 113.0 / data_Mbps;
  return (rate_hz("JointCommandGroup") * group_us +
          drivers * (rate_hz("MotorFeedback") + rate_hz("MotorStatus") + rate_hz("Heartbeat")) *
              short_us +
          rate_hz("TimeSync") * short_us) /
         1e6;
}

TEST(BusLoad, ChosenLayoutFromDbcCycleTimes) {
  EXPECT_EQ(JointCommandGroup::kInfo.length, 48U);
  EXPECT_NEAR(hand_leg_load(6, 5.0) - hand_leg_load(5, 5.0), 0.0628, 5e-4);  // 62.8 ms/s per driver
  // The robot's leg bus: 4 drivers (config/plantard.toml).
  const double leg = hand_leg_load(4);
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

// The group frame's 6 slots all populated: over the budget at 1/5 Mbit/s since the frame carries
// the impedance gains (48 instead of 32 bytes); 5 drivers fit; 6 fit with an 8 Mbit/s data phase.
TEST(BusLoad, SixDriversPerLegNeedAFasterDataPhase) {
  EXPECT_NEAR(bus_load(layout::kLegBusSixDrivers, kFd1M5M), hand_leg_load(6), 1e-9);
  EXPECT_GT(hand_leg_load(6), 0.5);
  EXPECT_LE(hand_leg_load(5), 0.5);
  EXPECT_NEAR(bus_load(layout::kLegBusSixDrivers, kFd1M8M), hand_leg_load(6, 8.0), 1e-9);
  EXPECT_LE(hand_leg_load(6, 8.0), 0.5);
}

// Nodes per bus and kind as config/plantard.toml lists them (a line scan of its [[node]] tables,
// independent of plantard's loader).
std::map<std::string, std::map<std::string, int>> plantard_nodes_per_bus() {
  std::ifstream in(PLANTAR_PLANTARD_TOML);
  std::map<std::string, std::map<std::string, int>> count;
  std::string line, bus, type;
  bool in_node = false;
  auto flush = [&] {
    if (in_node && !bus.empty()) ++count[bus][type];
    bus.clear();
    type.clear();
  };
  auto value = [](const std::string& l) {
    const auto a = l.find('"');
    return l.substr(a + 1, l.find('"', a + 1) - a - 1);
  };
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) {
      flush();
      in_node = line.rfind("[[node]]", 0) == 0;
    } else if (in_node && line.rfind("bus =", 0) == 0) {
      bus = value(line);
    } else if (in_node && line.rfind("type =", 0) == 0) {
      type = value(line);
    }
  }
  flush();
  return count;
}

TEST(BusLoad, EveryBusOfPlantardTomlFits) {
  const auto buses = plantard_nodes_per_bus();
  ASSERT_EQ(buses.size(), 3U);
  for (const auto& [bus, kinds] : buses) {
    const int drivers = kinds.count("motor_driver") ? kinds.at("motor_driver") : 0;
    const int boards = kinds.count("imu_board") ? kinds.at("imu_board") : 0;
    ASSERT_TRUE(drivers == 0 || boards == 0) << bus << ": the layout keeps drives and feet apart";
    const double load =
        drivers > 0 ? hand_leg_load(drivers)
                    : (boards * (2 * rate_hz("ImuQuatA") * hand_fd_us(48) +
                                 rate_hz("ImuQuatC") * hand_fd_us(32) +
                                 (rate_hz("ImuBoardStatus") + rate_hz("Heartbeat")) * hand_fd_us(8)) +
                       rate_hz("TimeSync") * hand_fd_us(8)) /
                          1e6;
    std::printf("%-10s %d drivers %d IMU boards: %.1f %%\n", bus.c_str(), drivers, boards,
                100 * load);
    EXPECT_LE(load, layout::kMaxBusLoad) << bus;
    if (drivers > 0) {
      EXPECT_LE(drivers, layout::kDriversPerLegBus) << bus << ": bus_layout.hpp";
    }
  }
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
      {"leg bus, 4 drivers (chosen, x2)", bus_load(layout::kLegBus, kClassic1M),
       bus_load(layout::kLegBus, kFd1M5M)},
      {"leg bus, 6 drivers (group full)", bus_load(layout::kLegBusSixDrivers, kClassic1M),
       bus_load(layout::kLegBusSixDrivers, kFd1M5M)},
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
  std::printf("%-42s %16s %15.1f%% (FD 1/8 Mbit/s)\n", "leg bus, 6 drivers (group full)", "",
              100 * bus_load(layout::kLegBusSixDrivers, kFd1M8M));
}

}  // namespace
}  // namespace plantar::can
