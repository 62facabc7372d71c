#include "plantar/motor_driver/state_machine.hpp"

namespace plantar::motor_driver {

ControlResult DriveStateMachine::apply(NodeControl control, bool fault_condition_active) {
  if (state_ == DriveState::kFault) {
    if (control != NodeControl::kFaultReset) {
      return ControlResult::kRejectedInFault;
    }
    if (fault_condition_active) {
      return ControlResult::kRejectedFaultActive;
    }
    state_ = DriveState::kSwitchOnDisabled;
    return ControlResult::kAccepted;
  }
  switch (control) {
    case NodeControl::kShutdown:
      state_ = DriveState::kReadyToSwitchOn;
      return ControlResult::kAccepted;
    case NodeControl::kEnable:
      if (state_ == DriveState::kQuickStopActive) {
        return ControlResult::kRejectedWrongState;  // leave quick stop by disable first
      }
      state_ = DriveState::kOperationEnabled;
      return ControlResult::kAccepted;
    case NodeControl::kDisable:
      if (state_ == DriveState::kSwitchOnDisabled) {
        return ControlResult::kRejectedWrongState;
      }
      state_ = DriveState::kReadyToSwitchOn;
      return ControlResult::kAccepted;
    case NodeControl::kQuickStop:
      if (state_ != DriveState::kOperationEnabled) {
        return ControlResult::kRejectedWrongState;
      }
      state_ = DriveState::kQuickStopActive;
      return ControlResult::kAccepted;
    case NodeControl::kFaultReset:
      return ControlResult::kRejectedWrongState;
  }
  return ControlResult::kRejectedWrongState;
}

const char* drive_state_name(DriveState s) {
  switch (s) {
    case DriveState::kSwitchOnDisabled:
      return "switch-on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFault:
      return "fault";
  }
  return "unknown";
}

}  // namespace plantar::motor_driver
