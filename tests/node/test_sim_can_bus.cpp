// The sim port's CAN bus and the node's CanPort on it: broadcast to every other endpoint in
// order, no self-reception, FD rules, bounded queues, the tap and the fault hook.
#include <gtest/gtest.h>

#include <vector>

#include "plantar/hw/sim/sim_can_bus.hpp"
#include "plantar/node/can_port.hpp"

namespace {

using plantar::hw::CanFrame;
using plantar::hw::sim::SimCanBus;

CanFrame classic(std::uint32_t id, std::uint8_t first_byte) {
  CanFrame f{};
  f.id = id;
  f.length = 1;
  f.data[0] = first_byte;
  return f;
}

}  // namespace

TEST(SimCanBus, DeliversToEveryOtherEndpointInOrder) {
  SimCanBus bus;
  auto& a = bus.attach();
  auto& b = bus.attach();
  auto& c = bus.attach();
  ASSERT_TRUE(a.send(classic(0x100, 1)));
  ASSERT_TRUE(a.send(classic(0x101, 2)));
  CanFrame f{};
  EXPECT_FALSE(a.receive(f));  // no local loopback
  for (auto* endpoint : {&b, &c}) {
    ASSERT_TRUE(endpoint->receive(f));
    EXPECT_EQ(f.id, 0x100u);
    ASSERT_TRUE(endpoint->receive(f));
    EXPECT_EQ(f.data[0], 2);
    EXPECT_FALSE(endpoint->receive(f));
  }
  EXPECT_EQ(bus.frames_carried(), 2u);
}

TEST(SimCanBus, RefusesWhatTheControllerCannotSend) {
  SimCanBus classic_bus(false);
  auto& a = classic_bus.attach();
  CanFrame fd = classic(0x80, 0);
  fd.fd = true;
  fd.length = 32;
  EXPECT_FALSE(a.send(fd));  // FD frame on a classic controller
  SimCanBus fd_bus(true);
  auto& b = fd_bus.attach();
  fd.length = 33;  // not an FD length
  EXPECT_FALSE(b.send(fd));
  CanFrame too_long = classic(0x80, 0);
  too_long.length = 9;
  EXPECT_FALSE(b.send(too_long));
  EXPECT_FALSE(b.send(classic(0x800, 0)));  // not an 11-bit id
  b.set_bus_off(true);
  EXPECT_FALSE(b.send(classic(0x80, 0)));
}

TEST(SimCanBus, FullQueueCountsOverruns) {
  SimCanBus bus;
  auto& tx = bus.attach();
  auto& rx = bus.attach(4);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(tx.send(classic(0x100, static_cast<std::uint8_t>(i))));
  }
  EXPECT_EQ(rx.pending(), 4u);
  EXPECT_EQ(rx.error_state().rx_overruns, 6u);
}

TEST(SimCanBus, TapSeesWhatTheFaultHookLetsThrough) {
  SimCanBus bus;
  auto& tx = bus.attach();
  auto& rx = bus.attach();
  std::vector<std::uint32_t> tapped;
  bus.set_tap([&](const CanFrame& f) { tapped.push_back(f.id); });
  int n = 0;
  bus.set_fault_hook([&](CanFrame& f) {
    if (++n % 2 == 0) {
      return SimCanBus::Fate::kDrop;
    }
    f.data[0] ^= 0xFF;  // corrupt the rest
    return SimCanBus::Fate::kDeliver;
  });
  for (std::uint32_t id = 1; id <= 6; ++id) {
    ASSERT_TRUE(tx.send(classic(id, 0)));
  }
  EXPECT_EQ(tapped, (std::vector<std::uint32_t>{1, 3, 5}));
  CanFrame f{};
  ASSERT_TRUE(rx.receive(f));
  EXPECT_EQ(f.data[0], 0xFF);
}

TEST(CanPort, EncodesWithTheNodeIdAndDecodesBack) {
  SimCanBus bus;
  plantar::node::CanPort node(bus.attach(), 5);
  plantar::node::CanPort host(bus.attach(), 0);
  plantar::can::Heartbeat hb{};
  hb.node_state = plantar::can::NodeState::kOperational;
  hb.node_type = plantar::can::NodeType::kMotorDriver;
  hb.uptime_s = 12;
  hb.fw_minor = 3;
  ASSERT_TRUE(node.send(hb));
  plantar::can::Frame frame{};
  ASSERT_TRUE(host.receive(frame));
  EXPECT_EQ(frame.id, 0x3C0u | 5u);
  plantar::can::Heartbeat back{};
  ASSERT_TRUE(plantar::can::decode(frame, back).ok());
  EXPECT_EQ(back.uptime_s, 12u);
  EXPECT_EQ(back.fw_minor, 3);
  plantar::can::Heartbeat bad = hb;
  bad.uptime_s = 1u << 23;  // beyond the 23-bit signal
  EXPECT_FALSE(node.send(bad));
  EXPECT_EQ(node.tx_counters().encode_errors, 1u);
  EXPECT_EQ(node.tx_counters().sent, 1u);
}
