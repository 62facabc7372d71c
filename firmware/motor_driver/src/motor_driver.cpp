#include "plantar/motor_driver/motor_driver.hpp"

#include <cmath>

namespace plantar::motor_driver {
namespace {

// Clamps to [lo, hi]; a clamp is flagged and counted in `count`.
float clamp_counted(float value, float lo, float hi, bool& clamped, std::uint32_t& count) {
  if (value >= lo && value <= hi) {
    return value;
  }
  clamped = true;
  ++count;
  return value < lo ? lo : hi;
}

}  // namespace

MotorDriver::MotorDriver(const MotorDriverConfig& config)
    : config_(&config),
      measurement_(config),
      current_loop_(config),
      joint_loop_(config),
      fault_monitor_(config),
      calibration_(config) {
  measurement_.set_electrical_offset_rad(config.encoder_electrical_offset_rad);
}

bool MotorDriver::reconfigure() {
  if (power_stage_enabled()) {
    return false;
  }
  current_loop_ = CurrentLoop(*config_);
  joint_loop_ = JointLoop(*config_);
  joint_loop_.reset(measurements_.output_angle_rad);
  measurement_.set_electrical_offset_rad(config_->encoder_electrical_offset_rad);
  return true;
}

ControlResult MotorDriver::start_encoder_calibration() {
  if (state_.state() == DriveState::kFault) {
    return ControlResult::kRejectedInFault;
  }
  if (state_.power_stage_enabled() || calibration_.running()) {
    return ControlResult::kRejectedWrongState;
  }
  if (active_ != 0u) {
    return ControlResult::kRejectedFaultActive;
  }
  current_loop_.reset();
  calibration_.start();
  return ControlResult::kAccepted;
}

hw::PwmCommand MotorDriver::run_calibration(const hw::MotorSensorSample& sample) {
  if (state_.state() == DriveState::kFault) {
    calibration_.abort();
    return coast();
  }
  const float motor_rad = measurements_.output_angle_rad * config_->gear_ratio;
  const CalibrationDrive drive =
      calibration_.step(measurement_.raw_electrical_angle_rad(sample), motor_rad);
  if (calibration_.status() == CalibrationStatus::kSucceeded) {
    measurement_.set_electrical_offset_rad(calibration_.offset_rad());
  } else if (calibration_.status() == CalibrationStatus::kFailed) {
    latch(fault_bit(Fault::kCalibrationFailed), Fault::kCalibrationFailed);
  }
  if (!calibration_.running()) {
    current_loop_.reset();
    return coast();
  }
  return drive_currents(drive.forced_angle_rad, 0.0f, drive.id_ref_A, 0.0f);
}

hw::PwmCommand MotorDriver::drive_currents(float electrical_angle_rad, float electrical_speed_rad_s,
                                           float id_ref_A, float iq_ref_A) {
  last_current_ = current_loop_.step(
      {{measurements_.current_A[0], measurements_.current_A[1], measurements_.current_A[2]},
       measurements_.bus_V,
       electrical_angle_rad,
       electrical_speed_rad_s,
       id_ref_A,
       iq_ref_A});
  if (last_current_.invalid) {
    latch(fault_bit(Fault::kInvalidSensorData), Fault::kInvalidSensorData);
    return coast();
  }
  return {{last_current_.duty[0], last_current_.duty[1], last_current_.duty[2]}, true};
}

void MotorDriver::report_deadline_overrun() {
  overrun_reported_ = true;
}

void MotorDriver::latch(FaultBits faults, Fault first) {
  if (latched_ == 0u) {
    first_fault_ = first;
  }
  latched_ = static_cast<FaultBits>(latched_ | faults);
  state_.enter_fault();
}

ControlResult MotorDriver::control(NodeControl control) {
  if (calibration_.running()) {
    // Disable and quick stop abort a calibration; nothing else may start meanwhile.
    if (control != NodeControl::kDisable && control != NodeControl::kQuickStop) {
      return ControlResult::kRejectedWrongState;
    }
    calibration_.abort();
    current_loop_.reset();
    return ControlResult::kAccepted;
  }
  const bool was_powered = state_.power_stage_enabled();
  const ControlResult result = state_.apply(control, active_ != 0u);
  if (result != ControlResult::kAccepted) {
    return result;
  }
  if (control == NodeControl::kFaultReset) {
    // The I2t filter is not cleared: it stands for the winding's heat, which a reset does not
    // remove (the reset is accepted once it is back under budget, and it keeps decaying).
    latched_ = 0;
    first_fault_ = Fault::kNone;
  }
  if (state_.state() == DriveState::kOperationEnabled && !was_powered) {
    // Start by holding the present position: enabling never makes the joint jump.
    joint_loop_.reset(measurements_.output_angle_rad);
    current_loop_.reset();
    last_command_period_ = periods_;
  }
  return result;
}

CommandResult MotorDriver::command(const JointReference& reference) {
  if (state_.state() != DriveState::kOperationEnabled) {
    return CommandResult::kRejectedNotEnabled;
  }
  if (!std::isfinite(reference.position_rad) || !std::isfinite(reference.velocity_rad_s) ||
      !std::isfinite(reference.torque_ff_Nm)) {
    return CommandResult::kRejectedNotFinite;
  }
  const MotorDriverConfig& c = *config_;
  const float torque_max = c.phase_current_limit_A * c.output_torque_per_A();
  bool clamped = false;
  const JointReference limited{
      clamp_counted(reference.position_rad, c.position_min_rad, c.position_max_rad, clamped,
                    clamps_.position),
      clamp_counted(reference.velocity_rad_s, -c.velocity_max_rad_s, c.velocity_max_rad_s, clamped,
                    clamps_.velocity),
      clamp_counted(reference.torque_ff_Nm, -torque_max, torque_max, clamped, clamps_.torque_ff)};
  joint_loop_.set_target(limited);
  last_command_period_ = periods_;
  return clamped ? CommandResult::kClamped : CommandResult::kAccepted;
}

CommandResult MotorDriver::command_impedance(const ImpedanceReference& reference) {
  if (state_.state() != DriveState::kOperationEnabled) {
    return CommandResult::kRejectedNotEnabled;
  }
  const float fields[] = {reference.position_rad, reference.velocity_rad_s,
                          reference.torque_ff_Nm, reference.kp_Nm_per_rad,
                          reference.kd_Nms_per_rad};
  for (const float f : fields) {
    if (!std::isfinite(f)) {
      return CommandResult::kRejectedNotFinite;
    }
  }
  if (reference.kp_Nm_per_rad < 0.0f || reference.kd_Nms_per_rad < 0.0f) {
    return CommandResult::kRejectedNegativeGain;
  }
  const MotorDriverConfig& c = *config_;
  const float torque_max = c.phase_current_limit_A * c.output_torque_per_A();
  bool clamped = false;
  const ImpedanceReference limited{
      clamp_counted(reference.position_rad, c.position_min_rad, c.position_max_rad, clamped,
                    clamps_.position),
      clamp_counted(reference.velocity_rad_s, -c.velocity_max_rad_s, c.velocity_max_rad_s, clamped,
                    clamps_.velocity),
      clamp_counted(reference.torque_ff_Nm, -torque_max, torque_max, clamped, clamps_.torque_ff),
      clamp_counted(reference.kp_Nm_per_rad, 0.0f, kImpedanceKpMax_Nm_per_rad, clamped, clamps_.kp),
      clamp_counted(reference.kd_Nms_per_rad, 0.0f, kImpedanceKdMax_Nms_per_rad, clamped,
                    clamps_.kd)};
  joint_loop_.set_impedance(limited);
  last_command_period_ = periods_;
  return clamped ? CommandResult::kClamped : CommandResult::kAccepted;
}

float MotorDriver::damped_stop_iq_A() const {
  const float torque = -config_->damped_stop_Nms_per_rad * measurements_.output_velocity_rad_s;
  const float limit = config_->phase_current_limit_A;
  return std::fmax(-limit, std::fmin(limit, torque / config_->output_torque_per_A()));
}

void MotorDriver::run_joint_loop(float current_limit_A) {
  if (periods_ % static_cast<std::uint64_t>(config_->joint_rate_divider) != 0u) {
    return;
  }
  last_joint_ = joint_loop_.step(measurements_.output_angle_rad,
                                 measurements_.output_velocity_rad_s, current_limit_A);
  if (!last_joint_.valid) {
    latch(fault_bit(Fault::kInvalidSensorData), Fault::kInvalidSensorData);
  }
}

hw::PwmCommand MotorDriver::coast() const {
  return {{0.5f, 0.5f, 0.5f}, false};
}

hw::PwmCommand MotorDriver::on_pwm_period(const hw::MotorSensorSample& sample) {
  if (!measurement_.initialised()) {
    measurement_.initialise(sample);
  }
  measurements_ = measurement_.process(sample);
  const FaultCheck check = fault_monitor_.check(measurements_);
  active_ = check.active;
  Fault first = check.first;
  if (overrun_reported_) {
    active_ = static_cast<FaultBits>(active_ | fault_bit(Fault::kDeadlineOverrun));
    first = first == Fault::kNone ? Fault::kDeadlineOverrun : first;
    overrun_reported_ = false;
  }
  const float elapsed_s =
      static_cast<float>(periods_ - last_command_period_) * config_->pwm_period_s();
  if (state_.state() == DriveState::kOperationEnabled && elapsed_s > config_->command_timeout_s) {
    latch(fault_bit(Fault::kCommandTimeout), Fault::kCommandTimeout);
  }
  if (active_ != 0u) {
    latch(active_, first);
  }
  ++periods_;

  if (calibration_.running()) {
    return run_calibration(sample);
  }
  const bool timeout_only = latched_ == fault_bit(Fault::kCommandTimeout);
  const bool damped_stop_after_timeout =
      timeout_only && config_->timeout_reaction == TimeoutReaction::kDampedStop;
  float iq_ref = 0.0f;
  if (state_.state() == DriveState::kOperationEnabled) {
    run_joint_loop(check.current_limit_A);
    iq_ref = last_joint_.iq_ref_A;
  } else if (state_.state() == DriveState::kQuickStopActive || damped_stop_after_timeout) {
    iq_ref = damped_stop_iq_A();
  } else {
    current_loop_.reset();
    joint_loop_.reset(measurements_.output_angle_rad);
    return coast();
  }
  if (state_.state() == DriveState::kFault && !damped_stop_after_timeout) {
    return coast();
  }
  return drive_currents(measurements_.electrical_angle_rad, measurements_.electrical_speed_rad_s,
                        0.0f, iq_ref);
}

DriverStatus MotorDriver::status() const {
  return {state_.state(),
          latched_,
          first_fault_,
          measurements_.output_angle_rad,
          measurements_.output_velocity_rad_s,
          last_joint_.torque_Nm,
          last_current_.current_A.q,
          measurements_.bus_V,
          measurements_.winding_C,
          periods_};
}

}  // namespace plantar::motor_driver
