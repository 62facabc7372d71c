#include "plantar/imu_board/imu_board_node.hpp"

#include <type_traits>

#include "plantar/can/heartbeat.hpp"
#include "plantar/node/param_store.hpp"

namespace plantar::imu_board {
namespace {

constexpr std::uint32_t kUsPerMs = 1000u;
// Largest Q15 value the DBC's quaternion signals carry (32767 / 32768).
constexpr float kQ15Max = 0.999969482421875f;
constexpr const can::SignalInfo& kSupplySignal = can::ImuBoardStatus::kSignals[5];
static_assert(kSupplySignal.name == "supply_voltage_V");

float clamp(float v, float lo, float hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// q and -q are the same rotation: send w >= 0, each component in the Q15 range.
Quaternionf wire_quaternion(const Quaternionf& q) {
  const float s = q.w < 0.0f ? -1.0f : 1.0f;
  return {clamp(s * q.w, -1.0f, kQ15Max), clamp(s * q.x, -1.0f, kQ15Max),
          clamp(s * q.y, -1.0f, kQ15Max), clamp(s * q.z, -1.0f, kQ15Max)};
}

// Signals of slot j in ImuQuatA/B/C: crc, alive_counter, then (qw, qx, qy, qz, status) per IMU.
template <class Message>
void fill_quaternions(Message& m, std::size_t first, std::size_t count, const Acquisition& acq) {
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t slot = first + j;
    const ImuStatus status = acq.reading(slot).status;
    const Quaternionf q =
        status == ImuStatus::kOk ? wire_quaternion(acq.quaternion(slot)) : Quaternionf{0, 0, 0, 0};
    const std::size_t base = 2 + 5 * j;
    can::set_signal(m, base + 0, static_cast<double>(q.w));
    can::set_signal(m, base + 1, static_cast<double>(q.x));
    can::set_signal(m, base + 2, static_cast<double>(q.y));
    can::set_signal(m, base + 3, static_cast<double>(q.z));
    can::set_signal(m, base + 4, static_cast<double>(static_cast<std::uint8_t>(status)));
  }
}

}  // namespace

ImuBoardNode::ImuBoardNode(hw::CanController& can, hw::SpiMaster& spi,
                           hw::ParameterStorage* storage, const ImuBoardConfig& defaults)
    : port_(can, static_cast<std::uint8_t>(defaults.node_id)),
      storage_(storage),
      config_(defaults),
      acq_(spi),
      quat_period_(can::ImuQuatA::kInfo.cycle_time_ms * kUsPerMs),
      status_period_(can::ImuBoardStatus::kInfo.cycle_time_ms * kUsPerMs),
      heartbeat_period_(can::Heartbeat::kInfo.cycle_time_ms * kUsPerMs),
      raw_period_(0) {}

bool ImuBoardNode::start(std::uint64_t now_us) {
  ImuBoardConfig stored = config_;
  if (storage_ != nullptr &&
      node::load_parameters(kParamTable, stored, *storage_) == node::StoreResult::kOk &&
      acq_.start(stored)) {
    config_ = stored;
  } else if (!acq_.start(config_)) {
    return false;
  }
  (void)now_us;
  reset_schedules();
  update_state();
  return true;
}

std::uint32_t ImuBoardNode::cycle_period_us() const {
  return 1000000u / static_cast<std::uint32_t>(config_.sample_rate_Hz);
}

void ImuBoardNode::reset_schedules() {
  raw_period_ = node::Periodic(
      config_.raw_rate_Hz > 0 ? 1000000u / static_cast<std::uint32_t>(config_.raw_rate_Hz) : 0u);
}

bool ImuBoardNode::apply(const ImuBoardConfig& candidate) {
  // The node id is the board's wiring, not a run-time choice.
  if (candidate.node_id != config_.node_id || !acq_.apply(candidate)) {
    return false;
  }
  config_ = candidate;
  reset_schedules();
  return true;
}

void ImuBoardNode::update_state() {
  for (std::size_t k = 0; k < kImuCount; ++k) {
    if (acq_.diagnostics(k).state == ChannelState::kCalibrating) {
      state_ = can::NodeState::kPreOperational;
      return;
    }
  }
  state_ = can::NodeState::kOperational;
}

void ImuBoardNode::on_cycle(std::uint64_t now_us) {
  acq_.run_cycle(now_us);
  update_state();
  stream(now_us);
  receive();
}

void ImuBoardNode::stream(std::uint64_t now_us) {
  if (quat_period_.due(now_us)) {
    send_quaternions();
  }
  if (raw_period_.due(now_us)) {
    send_raw();
  }
  if (status_period_.due(now_us)) {
    send_board_status();
  }
  if (heartbeat_period_.due(now_us)) {
    send_heartbeat(now_us);
  }
}

void ImuBoardNode::send_quaternions() {
  can::ImuQuatA a{};
  a.alive_counter = quat_counter_[0].next();
  fill_quaternions(a, 0, 5, acq_);
  port_.send(a);
  can::ImuQuatB b{};
  b.alive_counter = quat_counter_[1].next();
  fill_quaternions(b, 5, 5, acq_);
  port_.send(b);
  can::ImuQuatC c{};
  c.alive_counter = quat_counter_[2].next();
  fill_quaternions(c, 10, 3, acq_);
  port_.send(c);
}

// Three frames per set: IMUs 0..4, 5..9, 10..12 (the last two slots of the third frame zero).
// Values as measured (no bias correction), clamped to the DBC's ±2 g / ±2000 °/s.
void ImuBoardNode::send_raw() {
  const ImuScale scale = acq_.scale();
  for (std::uint8_t first = 0; first < kImuCount; first = static_cast<std::uint8_t>(first + 5)) {
    can::ImuRaw m{};
    m.alive_counter = raw_counter_.next();
    m.first_imu = first;
    for (std::size_t j = 0; j < 5 && first + j < kImuCount; ++j) {
      const ImuSampleSi si = to_si(acq_.reading(first + j).raw, scale);
      for (std::size_t i = 0; i < 3; ++i) {
        const float a = clamp(si.accel_mps2[i], -19.6133f, 19.6127f);
        const float g = clamp(si.gyro_rad_s[i], -34.8725f, 34.8714f);
        can::set_signal(m, 3 + 6 * j + i, static_cast<double>(a));
        can::set_signal(m, 6 + 6 * j + i, static_cast<double>(g));
      }
    }
    port_.send(m);
  }
}

void ImuBoardNode::send_board_status() {
  can::ImuBoardStatus m{};
  m.alive_counter = status_counter_.next();
  m.supply_voltage_V = clamp(supply_V_, 0.0f, static_cast<float>(kSupplySignal.maximum));
  float temp_sum = 0.0f;
  int temp_count = 0;
  bool missing = false;
  for (std::size_t k = 0; k < kImuCount; ++k) {
    const ImuReading& r = acq_.reading(k);
    if (r.fresh) {
      temp_sum += to_si(r.raw, acq_.scale()).temperature_degC;
      ++temp_count;
    }
    const ChannelState s = acq_.diagnostics(k).state;
    missing = missing || s == ChannelState::kAbsent || s == ChannelState::kWrongChip;
  }
  const float temp = temp_count > 0 ? temp_sum / static_cast<float>(temp_count) : 0.0f;
  m.board_temp_degC = static_cast<std::int8_t>(clamp(temp, -128.0f, 127.0f));
  m.imu_present_mask = acq_.present_mask();
  const std::uint32_t spi_errors = acq_.spi_error_count();
  if (spi_errors != last_spi_errors_) {
    m.fault_code = can::ImuBoardStatusFaultCode::kSpiError;
  } else if (missing) {
    m.fault_code = can::ImuBoardStatusFaultCode::kImuMissing;
  }
  last_spi_errors_ = spi_errors;
  m.spi_error_count = static_cast<std::uint16_t>(spi_errors > 65535u ? 65535u : spi_errors);
  port_.send(m);
}

void ImuBoardNode::send_heartbeat(std::uint64_t now_us) {
  can::Heartbeat m{};
  m.node_state = state_;
  m.node_type = can::NodeType::kImuBoard;
  m.alive_counter = heartbeat_counter_.next();
  m.uptime_s = can::heartbeat_uptime_s(now_us);
  m.fw_major = kFirmwareVersion[0];
  m.fw_minor = kFirmwareVersion[1];
  m.fw_patch = kFirmwareVersion[2];
  port_.send(m);
}

void ImuBoardNode::receive() {
  can::Frame frame{};
  while (port_.receive(frame)) {
    ++counters_.frames_received;
    const auto for_me = static_cast<std::uint8_t>(frame.id & can::kNodeIdMask) == port_.node_id();
    const can::Status s = can::decode_any(frame, [&](const auto& m, std::uint8_t node_id) {
      using M = std::decay_t<decltype(m)>;
      if constexpr (std::is_same_v<M, can::ImuConfig> || std::is_same_v<M, can::ParamRequest> ||
                    std::is_same_v<M, can::NodeControl>) {
        if (node_id == port_.node_id()) {
          handle(m);
        }
      }
    });
    if (!s.ok() && for_me) {
      ++counters_.decode_errors;
    }
  }
}

void ImuBoardNode::handle(const can::ImuConfig& m) {
  ImuBoardConfig candidate = config_;
  candidate.sample_rate_Hz = m.sample_rate_Hz;
  candidate.beta = m.madgwick_beta;
  candidate.raw_rate_Hz = m.raw_rate_Hz;
  candidate.gyro_range = static_cast<std::int32_t>(m.gyro_range);
  candidate.accel_range = static_cast<std::int32_t>(m.accel_range);
  candidate.filter_mode = m.filter_mode;
  candidate.enabled_mask = m.enabled_mask;
  if (apply(candidate)) {
    ++counters_.config_accepted;
  } else {
    ++counters_.config_rejected;
  }
}

void ImuBoardNode::handle(const can::ParamRequest& m) {
  ++counters_.param_requests;
  can::ParamResponse r{};
  r.operation = m.operation;
  r.value_type = m.value_type;
  r.sequence = m.sequence;
  r.index = m.index;
  const auto* entry = kParamTable.find(m.index, m.subindex);
  if (entry != nullptr) {
    r.value_type = entry->type;
  }
  if (m.operation == can::Operation::kRead) {
    const node::ParamOutcome o = kParamTable.read(config_, m.index, m.subindex);
    r.result = o.result;
    r.value_raw = o.value_raw;
  } else if (m.index == kStoreIndex && m.subindex == kStoreSubindex) {
    const bool ok =
        storage_ != nullptr && m.value_type == can::ValueType::kU32 &&
        m.value_raw == kStoreSignature &&
        node::save_parameters(kParamTable, config_, *storage_) == node::StoreResult::kOk;
    r.result = storage_ == nullptr ? can::Result::kUnknownIndex
                                   : (ok ? can::Result::kOk : can::Result::kOutOfRange);
    r.value_raw = m.value_raw;
    counters_.stores += ok ? 1u : 0u;
  } else {
    ImuBoardConfig candidate = config_;
    const node::ParamOutcome o =
        kParamTable.write(candidate, m.index, m.subindex, m.value_type, m.value_raw);
    r.result = o.result;
    r.value_raw = o.value_raw;
    if (o.result == can::Result::kOk && !apply(candidate)) {
      r.result = can::Result::kOutOfRange;
      r.value_raw = kParamTable.read(config_, m.index, m.subindex).value_raw;
    }
  }
  port_.send(r);
}

void ImuBoardNode::handle(const can::NodeControl& m) {
  if (m.command == can::Command::kReboot) {
    acq_.start(config_);
    update_state();
  }
}

}  // namespace plantar::imu_board
