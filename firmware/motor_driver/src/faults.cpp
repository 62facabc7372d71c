#include "plantar/motor_driver/faults.hpp"

namespace plantar::motor_driver {

const char* fault_name(Fault f) {
  switch (f) {
    case Fault::kNone:
      return "none";
    case Fault::kOvercurrent:
      return "overcurrent";
    case Fault::kI2t:
      return "i2t";
    case Fault::kOvervoltage:
      return "overvoltage";
    case Fault::kUndervoltage:
      return "undervoltage";
    case Fault::kEncoderFault:
      return "encoder fault";
    case Fault::kEncoderDisagreement:
      return "encoder disagreement";
    case Fault::kOvertemperature:
      return "overtemperature";
    case Fault::kDeadlineOverrun:
      return "deadline overrun";
    case Fault::kCommandTimeout:
      return "command timeout";
    case Fault::kInvalidSensorData:
      return "invalid sensor data";
    case Fault::kCalibrationFailed:
      return "calibration failed";
  }
  return "unknown";
}

}  // namespace plantar::motor_driver
