// The IMU board as a CAN node on the sim bus, seen from a host endpoint: what it streams and how
// often (DBC cycle times, E2E counters), that the wire carries the acquisition's quaternions and
// statuses (faults flagged within 10 ms end to end), and configuration over CAN: ImuConfig as a
// whole, ParamRequest reads/writes with their error results, store and reload, other nodes'
// frames ignored, reboot.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "imu_board_rig.hpp"
#include "plantar/hw/sim/sim_can_bus.hpp"
#include "plantar/hw/sim/sim_flash.hpp"
#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/imu_board/imu_board_node.hpp"

namespace {

namespace ib = plantar::imu_board;
namespace can = plantar::can;
namespace ps = plantar::sim;
using ib::ImuStatus;

constexpr std::uint8_t kNode = 33;

struct NodeRig {
  ps::ImuSensorParams params = ps::load_imu_sensor_params(ps::default_imu_config_path());
  std::vector<std::unique_ptr<ps::ProfileMotion>> motions;
  std::unique_ptr<plantar::hw::sim::SimImuBoard> board;
  plantar::hw::sim::SimCanBus bus{true};
  plantar::hw::sim::SimCanEndpoint& node_end = bus.attach(1024);
  plantar::hw::sim::SimCanEndpoint& host_end = bus.attach(100000);
  plantar::hw::sim::SimFlashStorage* flash;
  std::unique_ptr<ib::ImuBoardNode> node;
  std::uint64_t t_us = 0;
  std::vector<can::Frame> received;  // everything the host saw

  explicit NodeRig(plantar::hw::sim::SimFlashStorage* storage = nullptr,
                   const std::vector<ps::MotionProfile>& profiles = plantar::test::rest_profiles())
      : flash(storage) {
    std::vector<const ps::MotionSource*> sources;
    for (const auto& p : profiles) {
      motions.push_back(std::make_unique<ps::ProfileMotion>(p));
      sources.push_back(motions.back().get());
    }
    board = std::make_unique<plantar::hw::sim::SimImuBoard>(params, sources, 9);
    node = std::make_unique<ib::ImuBoardNode>(node_end, board->spi(), storage, ib::kDefaultConfig);
    node->set_supply_voltage(5.02f);
    EXPECT_TRUE(node->start(0));
  }

  void cycle() {
    board->advance_to(static_cast<double>(t_us) * 1e-6);
    node->on_cycle(t_us);
    t_us += node->cycle_period_us();
    plantar::hw::CanFrame f{};
    while (host_end.receive(f)) {
      received.push_back(plantar::node::to_protocol(f));
    }
  }
  void run_ms(int ms) {
    const std::uint64_t end = t_us + static_cast<std::uint64_t>(ms) * 1000u;
    while (t_us < end) {
      cycle();
    }
  }
  template <typename Message>
  void send(const Message& m, std::uint8_t node_id = kNode) {
    can::Frame f{};
    ASSERT_TRUE(can::encode(m, f, node_id).ok());
    ASSERT_TRUE(host_end.send(plantar::node::to_link(f)));
  }
  // Decoded frames of one message type, in order.
  template <typename Message>
  std::vector<Message> frames_of() const {
    std::vector<Message> out;
    for (const can::Frame& f : received) {
      Message m{};
      if (can::decode(f, m).ok()) {
        out.push_back(m);
      }
    }
    return out;
  }
  can::ParamResponse request(can::Operation op, std::uint16_t index, std::uint8_t sub,
                             can::ValueType type, std::uint32_t raw) {
    can::ParamRequest r{};
    r.operation = op;
    r.value_type = type;
    r.sequence = 5;
    r.index = index;
    r.subindex = sub;
    r.value_raw = raw;
    received.clear();
    send(r);
    cycle();
    const auto responses = frames_of<can::ParamResponse>();
    EXPECT_EQ(responses.size(), 1u);
    return responses.empty() ? can::ParamResponse{} : responses.back();
  }
};

// Status and quaternion of IMU k from the latest ImuQuatA/B/C frames.
struct WireImu {
  ImuStatus status;
  plantar::Quaternionf q;
};

template <typename Message>
void read_slots(const Message& m, std::size_t first, std::size_t count, std::vector<WireImu>& out) {
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t b = 2 + 5 * j;
    out[first + j] = {
        static_cast<ImuStatus>(static_cast<std::uint8_t>(can::get_signal(m, b + 4))),
        {static_cast<float>(can::get_signal(m, b)), static_cast<float>(can::get_signal(m, b + 1)),
         static_cast<float>(can::get_signal(m, b + 2)),
         static_cast<float>(can::get_signal(m, b + 3))}};
  }
}

std::vector<WireImu> latest_wire(const NodeRig& rig) {
  std::vector<WireImu> out(ib::kImuCount);
  const auto a = rig.frames_of<can::ImuQuatA>();
  const auto b = rig.frames_of<can::ImuQuatB>();
  const auto c = rig.frames_of<can::ImuQuatC>();
  EXPECT_FALSE(a.empty() || b.empty() || c.empty());
  if (!a.empty() && !b.empty() && !c.empty()) {
    read_slots(a.back(), 0, 5, out);
    read_slots(b.back(), 5, 5, out);
    read_slots(c.back(), 10, 3, out);
  }
  return out;
}

template <typename Message>
void expect_consecutive_counters(const std::vector<Message>& frames) {
  for (std::size_t i = 1; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].alive_counter, (frames[i - 1].alive_counter + 1) % 16);
  }
}

}  // namespace

TEST(ImuBoardNode, StreamsEveryMessageAtItsDbcRate) {
  NodeRig rig;
  rig.run_ms(1000);
  EXPECT_EQ(rig.frames_of<can::ImuQuatA>().size(), 500u);
  EXPECT_EQ(rig.frames_of<can::ImuQuatB>().size(), 500u);
  EXPECT_EQ(rig.frames_of<can::ImuQuatC>().size(), 500u);
  EXPECT_EQ(rig.frames_of<can::ImuBoardStatus>().size(), 100u);
  EXPECT_EQ(rig.frames_of<can::Heartbeat>().size(), 10u);
  EXPECT_TRUE(rig.frames_of<can::ImuRaw>().empty());  // raw_rate_Hz = 0
  expect_consecutive_counters(rig.frames_of<can::ImuQuatA>());
  expect_consecutive_counters(rig.frames_of<can::ImuQuatC>());
  expect_consecutive_counters(rig.frames_of<can::Heartbeat>());       // E2E-protected too
  expect_consecutive_counters(rig.frames_of<can::ImuBoardStatus>());  // and this, issue 12
  for (const can::Frame& f : rig.received) {
    EXPECT_EQ(f.id & can::kNodeIdMask, kNode);
  }
  EXPECT_EQ(rig.node->tx_counters().encode_errors, 0u);
  EXPECT_EQ(rig.node->tx_counters().queue_full, 0u);
  const auto status = rig.frames_of<can::ImuBoardStatus>().back();
  EXPECT_EQ(status.imu_present_mask, ib::kAllImusMask);
  EXPECT_NEAR(status.supply_voltage_V, 5.02, 1e-3);
  EXPECT_EQ(status.board_temp_degC, 30);  // the chips' TEMP_OUT (config/imu_mpu9250.toml)
  EXPECT_EQ(status.fault_code, can::ImuBoardStatusFaultCode::kNone);
  const auto hb = rig.frames_of<can::Heartbeat>();
  EXPECT_EQ(hb.front().node_state, can::NodeState::kPreOperational);  // calibrating
  EXPECT_EQ(hb.back().node_state, can::NodeState::kOperational);
  EXPECT_EQ(hb.back().node_type, can::NodeType::kImuBoard);
}

TEST(ImuBoardNode, WireCarriesTheAcquisitionsQuaternionsAndStatuses) {
  NodeRig rig;
  rig.run_ms(100);  // calibrating: invalid, zeros
  for (const WireImu& w : latest_wire(rig)) {
    EXPECT_EQ(w.status, ImuStatus::kNotInitialised);
    EXPECT_EQ(w.q.w, 0.0f);
  }
  rig.run_ms(400);
  const std::vector<WireImu> wire = latest_wire(rig);
  for (std::size_t k = 0; k < ib::kImuCount; ++k) {
    ASSERT_EQ(wire[k].status, ImuStatus::kOk);
    plantar::Quaternionf q = rig.node->acquisition().quaternion(k);
    if (q.w < 0) {
      q = {-q.w, -q.x, -q.y, -q.z};
    }
    // The frame was sent in an earlier cycle than the one just run: at rest, within the filter's
    // per-cycle motion (beta / rate) plus half a Q15 step.
    EXPECT_NEAR(wire[k].q.w, q.w, 5e-4);
    EXPECT_NEAR(wire[k].q.x, q.x, 5e-4);
    EXPECT_NEAR(wire[k].q.y, q.y, 5e-4);
    EXPECT_NEAR(wire[k].q.z, q.z, 5e-4);
  }
}

TEST(ImuBoardNode, FaultOnTheWireWithin10ms) {
  for (ps::ImuFault fault :
       {ps::ImuFault::kAbsent, ps::ImuFault::kStuck, ps::ImuFault::kSaturated}) {
    NodeRig rig(nullptr, plantar::test::foot_link_profiles(0.5));
    rig.run_ms(1000);
    rig.received.clear();
    rig.board->imu(11).set_fault(fault);
    rig.run_ms(10);
    const std::vector<WireImu> wire = latest_wire(rig);
    EXPECT_NE(wire[11].status, ImuStatus::kOk) << static_cast<int>(fault);
    EXPECT_EQ(wire[11].q.w, 0.0f);
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      if (k != 11) {
        EXPECT_EQ(wire[k].status, ImuStatus::kOk) << k;
      }
    }
  }
}

TEST(ImuBoardNode, ImuConfigChangesRateModeSlotsAndRawStream) {
  NodeRig rig;
  rig.run_ms(400);
  can::ImuConfig cfg{};
  cfg.sample_rate_Hz = 500;
  cfg.madgwick_beta = 0.05f;
  cfg.raw_rate_Hz = 50;
  cfg.gyro_range = can::GyroRange::kDps1000;
  cfg.accel_range = can::AccelRange::kG4;
  cfg.filter_mode = can::FilterMode::kRobust;
  cfg.enabled_mask = ib::kAllImusMask & ~(1 << 12);
  rig.send(cfg);
  rig.run_ms(2);
  EXPECT_EQ(rig.node->counters().config_accepted, 1u);
  const ib::ImuBoardConfig& c = rig.node->config();
  EXPECT_EQ(c.sample_rate_Hz, 500);
  EXPECT_FLOAT_EQ(c.beta, 0.05f);
  EXPECT_EQ(c.filter_mode, ib::FilterMode::kRobust);
  EXPECT_EQ(c.gyro_range, 2);
  EXPECT_EQ(rig.node->cycle_period_us(), 2000u);
  EXPECT_EQ(rig.board->imu(0).register_value(0x19), 1);       // chip divider for 500 Hz
  EXPECT_EQ(rig.board->imu(0).register_value(0x1C), 1 << 3);  // ±4 g
  rig.received.clear();
  rig.run_ms(1000);
  EXPECT_EQ(rig.frames_of<can::ImuQuatA>().size(), 500u);  // every 2 ms cycle
  EXPECT_EQ(rig.frames_of<can::ImuRaw>().size(), 150u);    // 50 sets of 3 frames
  const std::vector<WireImu> wire = latest_wire(rig);
  EXPECT_EQ(wire[12].status, ImuStatus::kDisabled);
  EXPECT_EQ(wire[3].status, ImuStatus::kOk);
  // A raw set carries the sample of the cycle that sent it, in SI units (DBC resolution).
  rig.received.clear();
  while (rig.frames_of<can::ImuRaw>().empty()) {
    rig.cycle();
  }
  const can::ImuRaw last = rig.frames_of<can::ImuRaw>().back();
  ASSERT_EQ(last.first_imu, 10);
  const ib::ImuSampleSi si =
      ib::to_si(rig.node->acquisition().reading(10).raw, rig.node->acquisition().scale());
  EXPECT_NEAR(last.slot0_accel_z_mps2, si.accel_mps2[2], 3e-4);
  EXPECT_NEAR(last.slot0_gyro_x_rad_s, si.gyro_rad_s[0], 5.4e-4);
  EXPECT_EQ(last.slot3_accel_z_mps2, 0.0f);  // slot 13 does not exist
}

TEST(ImuBoardNode, MalformedAndForeignFramesChangeNothing) {
  NodeRig rig;
  rig.run_ms(10);
  can::ImuConfig cfg{};
  cfg.sample_rate_Hz = 200;
  cfg.enabled_mask = ib::kAllImusMask;
  rig.send(cfg, 34);  // the other foot's board
  can::Frame bad{};
  ASSERT_TRUE(can::encode(cfg, bad, kNode).ok());
  bad.data[0] = 20;  // sample rate 20 Hz: outside the DBC's [50|1000]
  bad.data[1] = 0;
  ASSERT_TRUE(rig.host_end.send(plantar::node::to_link(bad)));
  bad.length = 5;  // wrong length
  ASSERT_TRUE(rig.host_end.send(plantar::node::to_link(bad)));
  rig.run_ms(2);
  EXPECT_EQ(rig.node->config().sample_rate_Hz, 1000);
  EXPECT_EQ(rig.node->counters().decode_errors, 2u);
  EXPECT_EQ(rig.node->counters().config_accepted, 0u);
}

// The robust mode's parameters (issue 27): 0x2001/2 accel_tau_s and the appended 0x2001/8
// motion_gate_dps reach the acquisition and its filter settings; a time constant of 0 is refused.
TEST(ImuBoardNode, RobustModeParametersAreWrittenAndChecked) {
  NodeRig rig;
  rig.run_ms(5);
  using can::Operation;
  using can::Result;
  using can::ValueType;
  can::ParamResponse r = rig.request(Operation::kRead, 0x2001, 2, ValueType::kF32, 0);
  EXPECT_EQ(r.result, Result::kOk);
  EXPECT_FLOAT_EQ(std::bit_cast<float>(r.value_raw), 3.0f);  // config/imu_board.toml
  r = rig.request(Operation::kWrite, 0x2001, 2, ValueType::kF32,
                  std::bit_cast<std::uint32_t>(5.0f));
  EXPECT_EQ(r.result, Result::kOk);
  r = rig.request(Operation::kWrite, 0x2001, 8, ValueType::kF32,
                  std::bit_cast<std::uint32_t>(30.0f));
  EXPECT_EQ(r.result, Result::kOk);
  const plantar::QuasiInertialSettings<float> s =
      ib::robust_settings(rig.node->acquisition().config());
  EXPECT_FLOAT_EQ(s.accel_time_constant_s, 5.0f);
  EXPECT_NEAR(s.motion_gate_rad_s, 30.0f * 3.14159265f / 180.0f, 1e-6f);
  r = rig.request(Operation::kWrite, 0x2001, 2, ValueType::kF32,
                  std::bit_cast<std::uint32_t>(0.0f));
  EXPECT_EQ(r.result, Result::kOutOfRange);
  EXPECT_FLOAT_EQ(rig.node->acquisition().config().accel_tau_s, 5.0f);
}

TEST(ImuBoardNode, ParametersReadWriteWithTheirErrors) {
  NodeRig rig;
  rig.run_ms(5);
  using can::Operation;
  using can::Result;
  using can::ValueType;
  can::ParamResponse r = rig.request(Operation::kRead, 0x2001, 1, ValueType::kF32, 0);
  EXPECT_EQ(r.result, Result::kOk);
  EXPECT_EQ(r.sequence, 5);
  EXPECT_EQ(r.value_type, ValueType::kF32);
  EXPECT_FLOAT_EQ(std::bit_cast<float>(r.value_raw), 0.1f);
  r = rig.request(Operation::kWrite, 0x2001, 1, ValueType::kF32,
                  std::bit_cast<std::uint32_t>(0.25f));
  EXPECT_EQ(r.result, Result::kOk);
  EXPECT_FLOAT_EQ(rig.node->acquisition().config().beta, 0.25f);
  r = rig.request(Operation::kWrite, 0x2001, 1, ValueType::kF32,
                  std::bit_cast<std::uint32_t>(1.5f));
  EXPECT_EQ(r.result, Result::kOutOfRange);
  EXPECT_FLOAT_EQ(std::bit_cast<float>(r.value_raw), 0.25f);
  r = rig.request(Operation::kWrite, 0x2001, 1, ValueType::kI32, 1);
  EXPECT_EQ(r.result, Result::kTypeMismatch);
  r = rig.request(Operation::kWrite, 0x2006, 0, ValueType::kI32, 34);
  EXPECT_EQ(r.result, Result::kReadOnly);
  r = rig.request(Operation::kRead, 0x2999, 0, ValueType::kU32, 0);
  EXPECT_EQ(r.result, Result::kUnknownIndex);
  // Whole-object check: 13 slots x 100 us do not fit in a 1 ms cycle.
  r = rig.request(Operation::kWrite, 0x2000, 2, ValueType::kI32, 100);
  EXPECT_EQ(r.result, Result::kOutOfRange);
  EXPECT_EQ(rig.node->config().slot_time_us, 20);
  r = rig.request(Operation::kWrite, 0x2001, 0, ValueType::kU32, 2);  // madgwick_fixed
  EXPECT_EQ(r.result, Result::kOk);
  EXPECT_EQ(rig.node->acquisition().config().filter_mode, ib::FilterMode::kMadgwickFixed);
  r = rig.request(Operation::kWrite, ib::kStoreIndex, ib::kStoreSubindex, ValueType::kU32,
                  ib::kStoreSignature);
  EXPECT_EQ(r.result, Result::kUnknownIndex);  // no storage on this board
}

TEST(ImuBoardNode, StoredParametersSurviveAReboot) {
  plantar::hw::sim::SimFlashStorage flash(4096);
  {
    NodeRig rig(&flash);
    rig.run_ms(2);
    ASSERT_EQ(rig.request(can::Operation::kWrite, 0x2001, 1, can::ValueType::kF32,
                          std::bit_cast<std::uint32_t>(0.3f))
                  .result,
              can::Result::kOk);
    EXPECT_EQ(rig.request(can::Operation::kWrite, ib::kStoreIndex, ib::kStoreSubindex,
                          can::ValueType::kU32, 1234)
                  .result,
              can::Result::kOutOfRange);  // wrong signature: nothing stored
    EXPECT_EQ(rig.request(can::Operation::kWrite, ib::kStoreIndex, ib::kStoreSubindex,
                          can::ValueType::kU32, ib::kStoreSignature)
                  .result,
              can::Result::kOk);
  }
  NodeRig again(&flash);
  EXPECT_FLOAT_EQ(again.node->config().beta, 0.3f);
  EXPECT_FLOAT_EQ(again.node->acquisition().config().beta, 0.3f);
}

TEST(ImuBoardNode, RebootRestartsTheAcquisition) {
  NodeRig rig;
  rig.run_ms(400);
  EXPECT_EQ(rig.node->state(), can::NodeState::kOperational);
  can::NodeControl nc{};
  nc.command = can::Command::kReboot;
  rig.send(nc);
  rig.run_ms(2);
  EXPECT_EQ(rig.node->state(), can::NodeState::kPreOperational);
  rig.run_ms(300);
  EXPECT_EQ(rig.node->state(), can::NodeState::kOperational);
}
