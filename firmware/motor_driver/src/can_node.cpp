#include "plantar/motor_driver/can_node.hpp"

#include <cmath>

#include "plantar/boot/board_layout.hpp"
#include "plantar/can/heartbeat.hpp"
#include "plantar/can/joint_command_group.hpp"

namespace plantar::motor_driver {
namespace {

// The DBC's MotorStatus fault codes are the driver's stable fault codes (faults.hpp).
#define PLANTAR_SAME_CODE(dbc, fw) \
  static_assert(static_cast<int>(can::FaultCode::dbc) == static_cast<int>(Fault::fw))
PLANTAR_SAME_CODE(kNone, kNone);
PLANTAR_SAME_CODE(kOvercurrent, kOvercurrent);
PLANTAR_SAME_CODE(kI2t, kI2t);
PLANTAR_SAME_CODE(kOvervoltage, kOvervoltage);
PLANTAR_SAME_CODE(kUndervoltage, kUndervoltage);
PLANTAR_SAME_CODE(kEncoderFault, kEncoderFault);
PLANTAR_SAME_CODE(kEncoderDisagreement, kEncoderDisagreement);
PLANTAR_SAME_CODE(kOvertemperature, kOvertemperature);
PLANTAR_SAME_CODE(kDeadlineOverrun, kDeadlineOverrun);
PLANTAR_SAME_CODE(kCommandTimeout, kCommandTimeout);
PLANTAR_SAME_CODE(kInvalidSensorData, kInvalidSensorData);
PLANTAR_SAME_CODE(kCalibrationFailed, kCalibrationFailed);
#undef PLANTAR_SAME_CODE

// The drive's impedance gain limits are the DBC's ranges (a gain the bus can carry is one the
// drive takes unclamped).
static_assert(can::JointCommandGroup::kSignals[21].name == "j0_kp_Nm_per_rad" &&
              can::JointCommandGroup::kSignals[21].maximum == static_cast<double>(kImpedanceKpMax_Nm_per_rad));
static_assert(can::JointCommandGroup::kSignals[22].name == "j0_kd_Nms_per_rad" &&
              can::JointCommandGroup::kSignals[22].maximum == static_cast<double>(kImpedanceKdMax_Nms_per_rad));
static_assert(static_cast<int>(CommandResult::kRejectedNegativeGain) ==
              static_cast<int>(CommandOutcome::kRejectedNegativeGain));

// Commands may drop a frame or two (1 kHz stream); the command timeout guards staleness. A
// master silent for 100 ms is gone (the drive's default command timeout): the next frame starts
// a new sequence, so that a restarted plantard, whose counters start again at 0, is heard at
// its first frame - its fault reset is not refused as a repeat of the old master's last one.
constexpr can::E2eConfig kCommandE2e{3, 100000u};

std::uint32_t cycle_us(const can::MessageInfo& info) {
  return static_cast<std::uint32_t>(info.cycle_time_ms) * 1000u;
}

// Values outside a signal's range would make encode() refuse the whole frame: saturate them.
float saturate(float value, const can::SignalInfo& signal) {
  const auto lo = static_cast<float>(signal.minimum);
  const auto hi = static_cast<float>(signal.maximum);
  if (!std::isfinite(value)) {
    return 0.0f;
  }
  return std::fmax(lo, std::fmin(hi, value));
}

can::State protocol_state(DriveState s) {
  switch (s) {
    case DriveState::kSwitchOnDisabled:
      return can::State::kSwitchOnDisabled;
    case DriveState::kReadyToSwitchOn:
      return can::State::kReadyToSwitchOn;
    case DriveState::kOperationEnabled:
      return can::State::kOperationEnabled;
    case DriveState::kQuickStopActive:
      return can::State::kQuickStopActive;
    case DriveState::kFault:
      return can::State::kFault;
  }
  return can::State::kFault;
}

bool any(FaultBits bits, std::initializer_list<Fault> faults) {
  for (const Fault f : faults) {
    if ((bits & fault_bit(f)) != 0u) {
      return true;
    }
  }
  return false;
}

std::int16_t degC(float value_C) {
  return static_cast<std::int16_t>(std::lround(std::fmax(-40.0f, std::fmin(215.0f, value_C))));
}

// A count saturated at its signal's maximum (the DBC's unsigned counters).
std::uint8_t saturate_count(std::uint32_t n, const can::SignalInfo& signal) {
  const auto max = static_cast<std::uint32_t>(signal.maximum);
  return static_cast<std::uint8_t>(n > max ? max : n);
}

}  // namespace

MotorDriverNode::MotorDriverNode(MotorDriver& driver, MotorDriverConfig& config,
                                 const MotorDriverConfig& defaults, hw::CanController& can,
                                 hw::ParameterStorage& storage, const hw::Clock& clock,
                                 FirmwareVersion version)
    : driver_(&driver),
      config_(&config),
      defaults_(&defaults),
      storage_(&storage),
      clock_(&clock),
      version_(version),
      port_(can, static_cast<std::uint8_t>(config.can_node_id)),
      group_(static_cast<std::uint8_t>((config.can_node_id - 1) / 6 + 1)),
      slot_(static_cast<std::uint8_t>((config.can_node_id - 1) % 6)),
      control_rx_(kCommandE2e),
      command_rx_(kCommandE2e),
      group_rx_(kCommandE2e),
      feedback_every_(cycle_us(can::MotorFeedback::kInfo)),
      status_every_(cycle_us(can::MotorStatus::kInfo)),
      heartbeat_every_(cycle_us(can::Heartbeat::kInfo)) {}

node::StoreResult MotorDriverNode::boot() {
  boot_us_ = clock_->now_us();
  const std::int32_t node_id = config_->can_node_id;
  store_status_ = node::load_parameters(parameter_table(), *config_, *storage_);
  // The node id of a stored set applies from the next boot (the port is already addressed).
  config_->can_node_id = store_status_ == node::StoreResult::kOk ? config_->can_node_id : node_id;
  driver_->reconfigure();
  return store_status_;
}

void MotorDriverNode::poll(std::uint32_t max_frames) {
  const std::uint64_t now_us = clock_->now_us();
  control_rx_.poll(now_us);  // a silent master: the next frame starts a new sequence
  command_rx_.poll(now_us);
  group_rx_.poll(now_us);
  can::Frame frame{};
  for (std::uint32_t n = 0; n < max_frames && port_.receive(frame); ++n) {
    on_frame(frame, now_us);
  }
  finish_calibration();
  if (feedback_every_.due(now_us)) {
    send_feedback();
  }
  if (status_every_.due(now_us)) {
    send_status();
  }
  if (heartbeat_every_.due(now_us)) {
    send_heartbeat(now_us);
  }
}

bool MotorDriverNode::e2e_accept(can::E2eReceiver& receiver, const can::Frame& frame,
                                 std::uint64_t now_us) {
  const can::E2eStatus s = receiver.on_frame(frame, now_us);
  if (s == can::E2eStatus::kOk || s == can::E2eStatus::kOkSomeLost) {
    return true;
  }
  ++counters_.e2e_errors;
  return false;
}

template <typename Message>
bool MotorDriverNode::decode_protected(const can::Frame& frame, Message& m,
                                       can::E2eReceiver& receiver, std::uint64_t now_us) {
  if (!can::decode(frame, m).ok()) {
    // A CRC failure is the E2E check's to count; anything else is a malformed frame.
    if (can::e2e_crc_ok(frame)) {
      ++counters_.decode_errors;
    } else {
      ++counters_.e2e_errors;
      ++counters_.e2e_crc_errors;
    }
    return false;
  }
  return e2e_accept(receiver, frame, now_us);
}

void MotorDriverNode::on_frame(const can::Frame& frame, std::uint64_t now_us) {
  const std::uint32_t base = frame.id & ~can::kNodeIdMask;
  const std::uint32_t addressee = frame.id & can::kNodeIdMask;
  const bool for_me = addressee == port_.node_id();
  if (base == can::TimeSync::kInfo.base_id && addressee == 0u) {
    can::TimeSync m{};
    if (can::decode(frame, m).ok()) {
      host_offset_us_ =
          static_cast<std::int64_t>(m.host_time_us) - static_cast<std::int64_t>(now_us);
    }
    return;
  }
  const bool group_frame = base == can::JointCommandGroup::kInfo.base_id && addressee == group_;
  if (!for_me && !group_frame) {
    return;  // another node's traffic (or our own kind of message from a peer driver)
  }
  if (base == can::NodeControl::kInfo.base_id) {
    can::NodeControl m{};
    if (decode_protected(frame, m, control_rx_, now_us)) on_node_control(m);
  } else if (base == can::MotorCommand::kInfo.base_id) {
    can::MotorCommand m{};
    if (decode_protected(frame, m, command_rx_, now_us)) {
      // No gains in the 8-byte frame: impedance only through the group command.
      on_joint_command(m.mode, {m.position_rad, m.velocity_rad_s, m.torque_ff_Nm, 0.0f, 0.0f},
                       false);
    }
  } else if (group_frame) {
    can::JointCommandGroup m{};
    if (!decode_protected(frame, m, group_rx_, now_us)) return;
    on_joint_command(m.mode, can::joint_slot(m, slot_), true);
  } else if (base == can::ParamRequest::kInfo.base_id) {
    can::ParamRequest m{};
    if (!can::decode(frame, m).ok()) {
      ++counters_.decode_errors;  // no response: the request could not be read (no sequence)
      return;
    }
    on_param_request(m);
  }
}

void MotorDriverNode::on_node_control(const can::NodeControl& m) {
  switch (m.command) {
    case can::Command::kEnable:
      driver_->control(NodeControl::kEnable);
      break;
    case can::Command::kDisable:
      driver_->control(NodeControl::kDisable);
      break;
    case can::Command::kQuickStop:
      driver_->control(NodeControl::kQuickStop);
      break;
    case can::Command::kFaultReset:
      driver_->control(NodeControl::kFaultReset);
      break;
    case can::Command::kReboot:
    case can::Command::kEnterBootloader:
      // Never with the bridge powered: disable first.
      if (!driver_->power_stage_enabled()) {
        request_ = m.command == can::Command::kReboot ? NodeRequest::kReboot
                                                      : NodeRequest::kEnterBootloader;
      }
      break;
  }
}

void MotorDriverNode::on_joint_command(can::Mode mode, const can::JointSlotCommand& c,
                                       bool has_gains) {
  ++counters_.commands;
  CommandOutcome outcome = CommandOutcome::kRejectedUnsupportedMode;
  if (mode == can::Mode::kHold) {
    // Hold where the joint was when holding began (not where it sags to under load).
    if (!holding_) {
      hold_position_rad_ = driver_->status().position_rad;
    }
    outcome = static_cast<CommandOutcome>(driver_->command({hold_position_rad_, 0.0f, 0.0f}));
    holding_ = outcome == CommandOutcome::kAccepted;
  } else if (mode == can::Mode::kPosition) {
    holding_ = false;
    outcome = static_cast<CommandOutcome>(
        driver_->command({c.position_rad, c.velocity_rad_s, c.torque_ff_Nm}));
  } else if (mode == can::Mode::kImpedance && has_gains) {
    holding_ = false;
    outcome = static_cast<CommandOutcome>(driver_->command_impedance(
        {c.position_rad, c.velocity_rad_s, c.torque_ff_Nm, c.kp_Nm_per_rad, c.kd_Nms_per_rad}));
  } else {
    holding_ = false;
  }
  counters_.last_command = outcome;
  if (outcome == CommandOutcome::kClamped) {
    ++counters_.clamped;
  } else if (outcome != CommandOutcome::kAccepted) {
    ++counters_.rejected;
  }
}

node::ParamOutcome MotorDriverNode::read_diagnostic(std::uint8_t subindex) const {
  const DriverStatus s = driver_->status();
  switch (static_cast<DiagnosticIndex>(subindex)) {
    case DiagnosticIndex::kLastCommandResult:
      return {node::Result::kOk, static_cast<std::uint32_t>(counters_.last_command)};
    case DiagnosticIndex::kClampedCommands:
      return {node::Result::kOk, counters_.clamped};
    case DiagnosticIndex::kRejectedCommands:
      return {node::Result::kOk, counters_.rejected};
    case DiagnosticIndex::kE2eErrors:
      return {node::Result::kOk, counters_.e2e_errors};
    case DiagnosticIndex::kDecodeErrors:
      return {node::Result::kOk, counters_.decode_errors};
    case DiagnosticIndex::kParamStoreStatus:
      return {node::Result::kOk, static_cast<std::uint32_t>(store_status_)};
    case DiagnosticIndex::kFirstFault:
      return {node::Result::kOk, static_cast<std::uint32_t>(s.first_fault)};
    case DiagnosticIndex::kLatchedFaults:
      return {node::Result::kOk, s.latched_faults};
    case DiagnosticIndex::kClampedPosition:
      return {node::Result::kOk, driver_->clamp_counters().position};
    case DiagnosticIndex::kClampedVelocity:
      return {node::Result::kOk, driver_->clamp_counters().velocity};
    case DiagnosticIndex::kClampedTorqueFf:
      return {node::Result::kOk, driver_->clamp_counters().torque_ff};
    case DiagnosticIndex::kClampedKp:
      return {node::Result::kOk, driver_->clamp_counters().kp};
    case DiagnosticIndex::kClampedKd:
      return {node::Result::kOk, driver_->clamp_counters().kd};
    case DiagnosticIndex::kJointMode: {
      const JointLoop& loop = driver_->joint_loop();
      return {node::Result::kOk,
              static_cast<std::uint32_t>(loop.mode()) + (loop.blending() ? 2u : 0u)};
    }
  }
  return {node::Result::kUnknownIndex, 0u};
}

// Indices that are commands or live values rather than configuration members.
node::ParamOutcome MotorDriverNode::handle_special_param(const can::ParamRequest& m,
                                                         bool& handled) {
  handled = true;
  const bool write = m.operation == can::Operation::kWrite;
  const bool u32 = m.value_type == can::ValueType::kU32;
  if (m.index == kParamBoard) {
    if (write) return {node::Result::kReadOnly, 0u};
    if (m.subindex == 0) return {node::Result::kOk, boot::kMotorDriverBoardId};
    if (m.subindex == 1) return {node::Result::kOk, static_cast<std::uint32_t>(boot::kSlotBytes)};
    return {node::Result::kUnknownIndex, 0u};
  }
  if (m.index == kParamDiagnostics || m.index == kParamDeviceType ||
      m.index == kParamFirmwareVersion || (m.index == kParamCalibration && m.subindex == 2)) {
    if (write) {
      return {node::Result::kReadOnly, 0u};
    }
    if (m.index == kParamDiagnostics) return read_diagnostic(m.subindex);
    if (m.index == kParamDeviceType)
      return {node::Result::kOk, static_cast<std::uint32_t>(can::NodeType::kMotorDriver)};
    if (m.index == kParamCalibration)
      return {node::Result::kOk,
              static_cast<std::uint32_t>(driver_->encoder_calibration().status())};
    const std::uint8_t parts[3] = {version_.major, version_.minor, version_.patch};
    if (m.subindex < 1 || m.subindex > 3) return {node::Result::kUnknownIndex, 0u};
    return {node::Result::kOk, parts[m.subindex - 1]};
  }
  const bool command =
      (m.index == kParamStore || m.index == kParamRestore || m.index == kParamCalibration) &&
      m.subindex == 1;
  if (!command) {
    handled = false;
    return {node::Result::kUnknownIndex, 0u};
  }
  if (!write) return {node::Result::kOk, 0u};
  if (!u32) return {node::Result::kTypeMismatch, 0u};
  // Flash erase stalls the CPU for ~1 s and a restore or calibration changes the loops.
  if (driver_->power_stage_enabled()) return {node::Result::kBusy, m.value_raw};
  if (m.index == kParamStore) {
    if (m.value_raw != kStoreSignature) return {node::Result::kOutOfRange, m.value_raw};
    store_status_ = node::save_parameters(parameter_table(), *config_, *storage_);
    return {
        store_status_ == node::StoreResult::kOk ? node::Result::kOk : node::Result::kStorageError,
        m.value_raw};
  }
  if (m.index == kParamRestore) {
    if (m.value_raw != kRestoreSignature) return {node::Result::kOutOfRange, m.value_raw};
    const std::int32_t node_id = config_->can_node_id;
    *config_ = *defaults_;
    config_->can_node_id = node_id;
    driver_->reconfigure();
    return {node::Result::kOk, m.value_raw};
  }
  if (m.value_raw != 1u) return {node::Result::kOutOfRange, m.value_raw};
  const ControlResult r = driver_->start_encoder_calibration();
  return {r == ControlResult::kAccepted ? node::Result::kOk : node::Result::kBusy, m.value_raw};
}

void MotorDriverNode::on_param_request(const can::ParamRequest& m) {
  bool handled = false;
  node::ParamOutcome outcome = handle_special_param(m, handled);
  can::ValueType type = m.value_type;
  if (!handled) {
    const ParameterTable& table = parameter_table();
    const auto* entry = table.find(m.index, m.subindex);
    type = entry != nullptr ? entry->type : m.value_type;
    if (m.operation == can::Operation::kRead) {
      outcome = table.read(*config_, m.index, m.subindex);
    } else if (driver_->power_stage_enabled() && entry != nullptr &&
               entry->access == node::ParamAccess::kReadWrite) {
      outcome = {node::Result::kBusy, entry->get(*config_)};
    } else {
      outcome = table.write(*config_, m.index, m.subindex, m.value_type, m.value_raw);
      if (outcome.result == node::Result::kOk) {
        driver_->reconfigure();
      }
    }
  }
  can::ParamResponse r{};
  r.operation = m.operation;
  r.value_type = type;
  r.sequence = m.sequence;
  r.index = m.index;
  r.result = outcome.result;
  r.value_raw = outcome.value_raw;
  port_.send(r);
}

void MotorDriverNode::finish_calibration() {
  const CalibrationStatus now = driver_->encoder_calibration().status();
  if (now == CalibrationStatus::kSucceeded && seen_calibration_ != now) {
    // The result becomes the parameter (saved with 0x1010.1 like any other).
    config_->encoder_electrical_offset_rad = driver_->encoder_calibration().offset_rad();
    driver_->reconfigure();
  }
  seen_calibration_ = now;
}

void MotorDriverNode::send_feedback() {
  const DriverStatus s = driver_->status();
  using F = can::MotorFeedback;
  F m{};
  m.alive_counter = feedback_counter_.next();
  m.state = protocol_state(s.state);
  m.position_rad = saturate(s.position_rad, F::kSignals[3]);
  m.velocity_rad_s = saturate(s.velocity_rad_s, F::kSignals[4]);
  m.torque_Nm = saturate(s.torque_Nm, F::kSignals[5]);
  const FaultBits f = s.latched_faults;
  m.fault_overcurrent = any(f, {Fault::kOvercurrent, Fault::kI2t}) ? 1 : 0;
  m.fault_overtemp = any(f, {Fault::kOvertemperature}) ? 1 : 0;
  m.fault_voltage = any(f, {Fault::kOvervoltage, Fault::kUndervoltage}) ? 1 : 0;
  const FaultBits named = static_cast<FaultBits>(
      fault_bit(Fault::kOvercurrent) | fault_bit(Fault::kI2t) | fault_bit(Fault::kOvertemperature) |
      fault_bit(Fault::kOvervoltage) | fault_bit(Fault::kUndervoltage));
  m.fault_other = (f & ~named) != 0u ? 1 : 0;
  port_.send(m);
}

void MotorDriverNode::send_status() {
  const DriverStatus s = driver_->status();
  const hw::CanErrorState e = port_.controller().error_state();
  using S = can::MotorStatus;
  static_assert(S::kSignals[3].name == "e2e_error_count" && S::kSignals[4].name == "bus_voltage_V");
  S m{};
  m.alive_counter = status_counter_.next();
  m.bus_voltage_V = saturate(s.bus_V, S::kSignals[4]);
  m.temp_winding_degC = degC(s.winding_C);
  m.temp_driver_degC = -40;  // this board has no bridge temperature sensor: DBC minimum
  m.fault_code = static_cast<can::FaultCode>(s.first_fault);
  m.can_tx_error_count = e.tx_error_count;
  m.can_rx_error_count = e.rx_error_count;
  m.e2e_error_count = saturate_count(counters_.e2e_errors, S::kSignals[3]);
  port_.send(m);
}

void MotorDriverNode::send_heartbeat(std::uint64_t now_us) {
  can::Heartbeat m{};
  m.node_state = driver_->power_stage_enabled() ? can::NodeState::kOperational
                                                : can::NodeState::kPreOperational;
  m.node_type = can::NodeType::kMotorDriver;
  m.alive_counter = heartbeat_counter_.next();
  m.uptime_s = can::heartbeat_uptime_s(now_us - boot_us_);
  m.fw_major = version_.major;
  m.fw_minor = version_.minor;
  m.fw_patch = version_.patch;
  port_.send(m);
}

}  // namespace plantar::motor_driver
