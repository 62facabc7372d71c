// CiA 402-like drive state machine: switch-on disabled -> ready to switch on -> operation
// enabled; quick stop; fault (latched until a fault reset with no fault still active).
#pragma once

#include <cstdint>

namespace plantar::motor_driver {

enum class DriveState : std::uint8_t {
  kSwitchOnDisabled = 0,
  kReadyToSwitchOn = 1,
  kOperationEnabled = 2,
  kQuickStopActive = 3,
  kFault = 4,
};

enum class NodeControl : std::uint8_t {
  kShutdown = 0,    // -> ready to switch on
  kEnable = 1,      // -> operation enabled (through ready)
  kDisable = 2,     // operation enabled -> ready to switch on
  kQuickStop = 3,   // operation enabled -> quick stop active
  kFaultReset = 4,  // fault -> switch-on disabled, when no fault is active
};

enum class ControlResult : std::uint8_t {
  kAccepted = 0,
  kRejectedInFault = 1,      // clear the fault first
  kRejectedFaultActive = 2,  // a fault condition is still present
  kRejectedWrongState = 3,   // the transition does not start from this state
};

class DriveStateMachine {
 public:
  DriveState state() const { return state_; }
  ControlResult apply(NodeControl control, bool fault_condition_active);
  void enter_fault() { state_ = DriveState::kFault; }
  bool power_stage_enabled() const {
    return state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  }

 private:
  DriveState state_{DriveState::kSwitchOnDisabled};
};

const char* drive_state_name(DriveState s);

}  // namespace plantar::motor_driver
