// The motor driver's parameters over CAN (ParamRequest / ParamResponse): the table binding
// CAN indices to MotorDriverConfig members, with ranges, plus the node's command and
// diagnostic indices. PARAMETERS.md lists them for users (a test keeps it in sync).
//
// Index ranges (CiA 301 style): 0x1000-0x1FFF node and communication, 0x2000-0x20FF joint
// loop, 0x2100-0x21FF current loop, 0x2200-0x22FF limits and faults, 0x2300-0x23FF encoder,
// 0x2400-0x24FF diagnostics (read-only), 0x3000-0x30FF hardware facts (read-only).
#pragma once

#include <cstdint>

#include "plantar/motor_driver/config.hpp"
#include "plantar/node/parameters.hpp"

namespace plantar::motor_driver {

// Node command indices (write a u32).
inline constexpr std::uint16_t kParamStore = 0x1010;             // subindex 1, value "save"
inline constexpr std::uint16_t kParamRestore = 0x1011;           // subindex 1, value "load"
inline constexpr std::uint32_t kStoreSignature = 0x65766173u;    // "save" (CiA 301)
inline constexpr std::uint32_t kRestoreSignature = 0x64616F6Cu;  // "load"
inline constexpr std::uint16_t kParamDeviceType = 0x1000;        // read: NodeType
inline constexpr std::uint16_t kParamFirmwareVersion = 0x1018;   // subindex 1..3: major..patch
inline constexpr std::uint16_t kParamBoard = 0x1008;  // .0 board id, .1 application slot bytes
inline constexpr std::uint16_t kParamCalibration = 0x2300;       // .1 write 1: start; .2 status
inline constexpr std::uint16_t kParamDiagnostics = 0x2400;       // see DiagnosticIndex

enum class DiagnosticIndex : std::uint8_t {
  kLastCommandResult = 0,  // CommandOutcome of the latest joint command
  kClampedCommands = 1,
  kRejectedCommands = 2,
  kE2eErrors = 3,         // command frames dropped by the E2E check
  kDecodeErrors = 4,      // frames for this node that failed to decode
  kParamStoreStatus = 5,  // StoreResult of the load at boot or of the last save
  kFirstFault = 6,        // Fault code
  kLatchedFaults = 7,     // FaultBits
  // Command values clamped to the drive's limits, per field (CommandClampCounters).
  kClampedPosition = 8,
  kClampedVelocity = 9,
  kClampedTorqueFf = 10,
  kClampedKp = 11,
  kClampedKd = 12,
  kJointMode = 13,  // JointMode in effect: 0 position, 1 impedance (+2 while crossfading)
};

// The result of a joint command from CAN (diagnostic 0x2400.0): the driver's CommandResult
// values, plus modes this firmware does not implement.
enum class CommandOutcome : std::uint8_t {
  kAccepted = 0,
  kClamped = 1,
  kRejectedNotEnabled = 2,
  kRejectedNotFinite = 3,
  kRejectedUnsupportedMode = 4,  // velocity and torque modes; impedance through MotorCommand
  kRejectedNegativeGain = 5,     // impedance kp or kd < 0
};

inline constexpr std::size_t kParameterCount = 33;
using ParameterTable = node::ParamTable<MotorDriverConfig, kParameterCount>;

// Whole-configuration checks the per-entry ranges cannot express.
bool config_consistent(const MotorDriverConfig& c);

const ParameterTable& parameter_table();

}  // namespace plantar::motor_driver
