// The robot's CAN layout (README.md, "Bus layout") as data, so the bus-load test and tools
// compute the budget from the DBC's cycle times instead of restating them.
//
// Chosen: three CAN FD buses at 1/5 Mbit/s.
//   leg bus (x2, can0 left / can1 right): the robot's 4 motor drivers per leg (config/plantard.toml:
//            hip roll, hip pitch, knee, ankle pitch), 1 kHz JointCommandGroup (one 48-byte frame
//            for the whole group, impedance gains included) + 4 x 1 kHz MotorFeedback,
//            MotorStatus, Heartbeat, TimeSync
//   foot bus (can2): both IMU boards, 2 x 13 IMU orientations at 500 Hz (3 frames per board)
// The group frame has 6 slots; a leg bus with all 6 drivers exceeds 50 % at 1/5 Mbit/s since the
// frame grew from 32 to 48 bytes (5 fit), and fits with an 8 Mbit/s data phase: kLegBusSixDrivers.
// Alternatives kept for the comparison table (at 6 drivers, as they were chosen against): per-node
// MotorCommand, and the IMU boards on the leg buses (two buses only). Both exceed 50 % on CAN FD;
// nothing fits on classic CAN.
#pragma once

#include <plantar/can/bus_load.hpp>
#include <plantar/can/messages.hpp>

namespace plantar::can::layout {

inline constexpr std::uint16_t kDriversPerLegBus = 4;  // the robot (config/plantard.toml)
inline constexpr std::uint16_t kGroupSlots = 6;        // JointCommandGroup's capacity
inline constexpr std::uint16_t kImuBoards = 2;

inline constexpr LoadEntry kLegBus[] = {
    {&JointCommandGroup::kInfo, 1},
    {&MotorFeedback::kInfo, kDriversPerLegBus},
    {&MotorStatus::kInfo, kDriversPerLegBus},
    {&Heartbeat::kInfo, kDriversPerLegBus},
    {&TimeSync::kInfo, 1},
};

// A leg with all 6 group slots populated (a 6-joint leg).
inline constexpr LoadEntry kLegBusSixDrivers[] = {
    {&JointCommandGroup::kInfo, 1},
    {&MotorFeedback::kInfo, kGroupSlots},
    {&MotorStatus::kInfo, kGroupSlots},
    {&Heartbeat::kInfo, kGroupSlots},
    {&TimeSync::kInfo, 1},
};

inline constexpr LoadEntry kFootBus[] = {
    {&ImuQuatA::kInfo, kImuBoards},  {&ImuQuatB::kInfo, kImuBoards},
    {&ImuQuatC::kInfo, kImuBoards},  {&ImuBoardStatus::kInfo, kImuBoards},
    {&Heartbeat::kInfo, kImuBoards}, {&TimeSync::kInfo, 1},
};

// Alternative A: one MotorCommand per driver instead of the group frame.
inline constexpr LoadEntry kLegBusPerNodeCommands[] = {
    {&MotorCommand::kInfo, kGroupSlots},
    {&MotorFeedback::kInfo, kGroupSlots},
    {&MotorStatus::kInfo, kGroupSlots},
    {&Heartbeat::kInfo, kGroupSlots},
    {&TimeSync::kInfo, 1},
};

// Alternative B: two buses only, each leg bus also carries its foot's IMU board.
inline constexpr LoadEntry kLegBusWithImuBoard[] = {
    {&JointCommandGroup::kInfo, 1},
    {&MotorFeedback::kInfo, kGroupSlots},
    {&MotorStatus::kInfo, kGroupSlots},
    {&Heartbeat::kInfo, kGroupSlots + 1},
    {&TimeSync::kInfo, 1},
    {&ImuQuatA::kInfo, 1},
    {&ImuQuatB::kInfo, 1},
    {&ImuQuatC::kInfo, 1},
    {&ImuBoardStatus::kInfo, 1},
};

inline constexpr double kMaxBusLoad = 0.5;

}  // namespace plantar::can::layout
