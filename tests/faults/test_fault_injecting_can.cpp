// The fault layer itself (hw/sim/fault_injecting_can.hpp): each fault at its configured rate
// (binomial bounds), one bit per corruption and only on corruptible frames, late frames behind
// newer ones, duplicates, bus-off in both directions and its recovery, the same faults for the
// same seed, and bad probabilities refused.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "plantar/hw/sim/fault_injecting_can.hpp"
#include "plantar/hw/sim/sim_can_bus.hpp"

namespace {

using plantar::hw::CanFrame;
using plantar::hw::sim::CanFaultSpec;
using plantar::hw::sim::FaultInjectingCan;
using plantar::hw::sim::SimCanBus;

struct TestClock final : plantar::hw::Clock {
  std::uint64_t now_us() const override { return us; }
  std::uint64_t us = 0;
};

CanFrame frame(std::uint32_t id, std::uint8_t n) {
  CanFrame f{};
  f.id = id;
  f.length = 8;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(n + i);
  return f;
}

struct Link {
  explicit Link(const CanFaultSpec& spec, FaultInjectingCan::Corruptible c = {})
      : node_end(bus.attach(1 << 16)), peer(bus.attach(1 << 16)), can(node_end, clock, spec, c) {}
  std::vector<CanFrame> at_peer() {
    std::vector<CanFrame> out;
    CanFrame f{};
    while (peer.receive(f)) out.push_back(f);
    return out;
  }
  SimCanBus bus{false};
  plantar::hw::sim::SimCanEndpoint& node_end;
  plantar::hw::sim::SimCanEndpoint& peer;
  TestClock clock;
  FaultInjectingCan can;
};

// |observed - n p| within 4.5 standard deviations of the binomial.
void expect_rate(std::uint64_t observed, std::uint64_t n, double p) {
  const double mean = static_cast<double>(n) * p;
  EXPECT_LE(std::fabs(static_cast<double>(observed) - mean),
            4.5 * std::sqrt(static_cast<double>(n) * p * (1 - p)))
      << observed << " of " << n << " at p = " << p;
}

}  // namespace

TEST(FaultInjectingCan, LosesFramesAtTheConfiguredRateBothWays) {
  for (const double p : {0.01, 0.2}) {
    Link link({.loss = p, .seed = 7});
    constexpr int kN = 20000;
    for (int k = 0; k < kN; ++k) ASSERT_TRUE(link.can.send(frame(0x101, 0)));
    const auto arrived = link.at_peer();
    EXPECT_EQ(arrived.size() + link.can.tx_counters().lost, static_cast<std::size_t>(kN));
    expect_rate(link.can.tx_counters().lost, kN, p);
    for (int k = 0; k < kN; ++k) link.peer.send(frame(0x102, 0));
    int received = 0;
    CanFrame f{};
    while (link.can.receive(f)) ++received;
    EXPECT_EQ(received + static_cast<int>(link.can.rx_counters().lost), kN);
    expect_rate(link.can.rx_counters().lost, kN, p);
  }
}

TEST(FaultInjectingCan, CorruptionFlipsOneBitOfCorruptibleFramesOnly) {
  Link link({.corrupt = 0.3, .seed = 3}, [](const CanFrame& f) { return f.id == 0x101; });
  constexpr int kN = 5000;
  for (int k = 0; k < kN; ++k) {
    ASSERT_TRUE(link.can.send(frame(0x101, static_cast<std::uint8_t>(k))));
    ASSERT_TRUE(link.can.send(frame(0x300, static_cast<std::uint8_t>(k))));
  }
  const auto arrived = link.at_peer();
  ASSERT_EQ(arrived.size(), 2u * kN);
  std::uint64_t flipped = 0;
  for (std::size_t i = 0; i < arrived.size(); ++i) {
    const CanFrame sent = frame(arrived[i].id, static_cast<std::uint8_t>(i / 2));
    int bits = 0;
    for (int b = 0; b < 8; ++b) bits += std::popcount(unsigned(sent.data[b] ^ arrived[i].data[b]));
    if (arrived[i].id == 0x300) {
      ASSERT_EQ(bits, 0) << "a frame the predicate excludes was corrupted";
    } else {
      ASSERT_LE(bits, 1);
      flipped += static_cast<std::uint64_t>(bits);
    }
  }
  EXPECT_EQ(flipped, link.can.tx_counters().corrupted);
  expect_rate(flipped, kN, 0.3);
}

TEST(FaultInjectingCan, DelayedFramesArriveLateBehindNewerOnes) {
  Link link({.delay = 1.0, .delay_us = 5000, .seed = 1});
  link.can.send(frame(0x101, 1));
  link.clock.us = 4999;
  link.can.release_due();
  EXPECT_TRUE(link.at_peer().empty());
  link.clock.us = 5000;
  link.can.release_due();
  EXPECT_EQ(link.at_peer().size(), 1u);
  // Half delayed: the stream arrives reordered, nothing lost.
  Link mixed({.delay = 0.5, .delay_us = 3000, .seed = 11});
  for (int k = 0; k < 100; ++k) {
    mixed.clock.us = static_cast<std::uint64_t>(k) * 1000;
    mixed.can.send(frame(0x101, static_cast<std::uint8_t>(k)));
  }
  mixed.clock.us = 200000;
  mixed.can.release_due();
  const auto arrived = mixed.at_peer();
  ASSERT_EQ(arrived.size(), 100u);
  int out_of_order = 0;
  for (std::size_t i = 1; i < arrived.size(); ++i)
    out_of_order += arrived[i].data[0] < arrived[i - 1].data[0];
  EXPECT_GT(out_of_order, 10);
  expect_rate(mixed.can.tx_counters().delayed, 100, 0.5);
}

TEST(FaultInjectingCan, DuplicatesBothWays) {
  Link link({.duplicate = 1.0, .seed = 1});
  link.can.send(frame(0x101, 9));
  const auto arrived = link.at_peer();
  ASSERT_EQ(arrived.size(), 2u);
  EXPECT_EQ(arrived[0].data[0], arrived[1].data[0]);
  link.peer.send(frame(0x102, 4));
  CanFrame f{};
  EXPECT_TRUE(link.can.receive(f));
  EXPECT_TRUE(link.can.receive(f));
  EXPECT_FALSE(link.can.receive(f));
  EXPECT_EQ(link.can.rx_counters().duplicated, 1u);
}

TEST(FaultInjectingCan, BusOffIsDeafAndMuteUntilItRecovers) {
  Link link({});
  link.can.bus_off_until(10000);
  EXPECT_TRUE(link.can.error_state().bus_off);
  EXPECT_FALSE(link.can.send(frame(0x101, 0)));
  link.peer.send(frame(0x102, 0));
  CanFrame f{};
  EXPECT_FALSE(link.can.receive(f));
  EXPECT_TRUE(link.at_peer().empty());
  link.clock.us = 10000;
  EXPECT_FALSE(link.can.error_state().bus_off);
  EXPECT_TRUE(link.can.send(frame(0x101, 0)));
  EXPECT_EQ(link.at_peer().size(), 1u);
  EXPECT_FALSE(link.can.receive(f)) << "a frame sent while bus-off must not arrive later";
  link.peer.send(frame(0x102, 0));
  EXPECT_TRUE(link.can.receive(f));
  EXPECT_EQ(link.can.tx_counters().bus_off, 1u);
  EXPECT_EQ(link.can.rx_counters().bus_off, 1u);
}

TEST(FaultInjectingCan, SameSeedSameFaultsAndBadProbabilitiesRefused) {
  const auto lost_pattern = [](std::uint64_t seed) {
    Link link({.loss = 0.2, .seed = seed});
    std::vector<bool> pattern;
    for (int k = 0; k < 200; ++k) {
      const auto before = link.can.tx_counters().lost;
      link.can.send(frame(0x101, 0));
      pattern.push_back(link.can.tx_counters().lost != before);
    }
    return pattern;
  };
  EXPECT_EQ(lost_pattern(5), lost_pattern(5));
  EXPECT_NE(lost_pattern(5), lost_pattern(6));
  for (const double bad : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(Link({.loss = bad}), std::invalid_argument) << bad;
    EXPECT_THROW(Link({.delay = bad}), std::invalid_argument) << bad;
  }
}
