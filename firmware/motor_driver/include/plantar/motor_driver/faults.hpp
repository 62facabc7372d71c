// Fault codes of the motor driver. The numbers are stable (they travel over CAN and into logs):
// never renumber, only append. Faults latch until a fault reset in the state machine.
#pragma once

#include <cstdint>

namespace plantar::motor_driver {

enum class Fault : std::uint8_t {
  kNone = 0,
  kOvercurrent = 1,          // instantaneous phase current above 1.25 x the limit
  kI2t = 2,                  // thermal current integral over its budget
  kOvervoltage = 3,          // bus above limits.bus_overvoltage_V (e.g. regeneration)
  kUndervoltage = 4,         // bus below limits.bus_undervoltage_V
  kEncoderFault = 5,         // an encoder reported invalid data
  kEncoderDisagreement = 6,  // motor angle / gear ratio and output angle differ
  kOvertemperature = 7,      // winding above thermal.fault_C
  kDeadlineOverrun = 8,      // a control step did not finish in its period
  kCommandTimeout = 9,       // no valid command within limits.command_timeout_s
  kInvalidSensorData = 10,   // non-finite or out-of-range conversion
  kCalibrationFailed = 11,   // encoder offset calibration did not converge
};

// Bit set of active/latched faults: bit (code - 1).
using FaultBits = std::uint16_t;

constexpr FaultBits fault_bit(Fault f) {
  return f == Fault::kNone ? FaultBits{0}
                           : static_cast<FaultBits>(1u << (static_cast<unsigned>(f) - 1u));
}

const char* fault_name(Fault f);

}  // namespace plantar::motor_driver
