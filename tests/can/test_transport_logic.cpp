// The parts of the transport that need no CAN socket: error frames -> bus state, TX back-off.
// (Everything with a socket runs under the vcan harness, tests/vcan/.)
#include <gtest/gtest.h>
#include <plantar/can/error_frame.hpp>
#include <plantar/can/socketcan.hpp>

namespace plantar::can {
namespace {

Frame error_frame(std::uint32_t error_class, std::uint8_t controller = 0) {
  Frame f;
  f.id = kErrFlag | error_class;
  f.length = 8;
  f.data[1] = controller;
  return f;
}

TEST(ErrorFrames, BusOffPassiveWarningAndRecovery) {
  ErrorFrameInfo info;
  ASSERT_TRUE(parse_error_frame(error_frame(0x040), info));  // CAN_ERR_BUSOFF
  EXPECT_TRUE(info.bus_off);
  EXPECT_EQ(next_bus_state(BusState::kErrorActive, info), BusState::kBusOff);

  ASSERT_TRUE(parse_error_frame(error_frame(0x004, 0x20), info));  // CRTL, TX passive
  EXPECT_TRUE(info.error_passive);
  EXPECT_EQ(next_bus_state(BusState::kErrorWarning, info), BusState::kErrorPassive);

  ASSERT_TRUE(parse_error_frame(error_frame(0x004, 0x04), info));  // CRTL, RX warning
  EXPECT_TRUE(info.warning);
  EXPECT_EQ(next_bus_state(BusState::kErrorActive, info), BusState::kErrorWarning);

  ASSERT_TRUE(parse_error_frame(error_frame(0x100), info));  // restarted
  EXPECT_EQ(next_bus_state(BusState::kBusOff, info), BusState::kErrorActive);

  Frame counters = error_frame(0x204, 0x10);  // CRTL + CNT: counters in data[6], data[7]
  counters.data[6] = 130;
  counters.data[7] = 5;
  ASSERT_TRUE(parse_error_frame(counters, info));
  EXPECT_EQ(info.tx_error_counter, 130);
  EXPECT_EQ(info.rx_error_counter, 5);

  Frame data;
  data.id = 0x123;
  EXPECT_FALSE(parse_error_frame(data, info));
}

TEST(TxBackoffTest, DoublesUpToTheCapAndResets) {
  TxBackoff backoff;
  const auto t0 = TxBackoff::Clock::now();
  EXPECT_TRUE(backoff.ready(t0));
  backoff.on_congestion(t0);
  EXPECT_FALSE(backoff.ready(t0));
  EXPECT_TRUE(backoff.ready(t0 + std::chrono::microseconds(50)));
  for (int i = 0; i < 20; ++i) backoff.on_congestion(t0);
  EXPECT_EQ(backoff.delay(), TxBackoff::kMax);
  backoff.on_success();
  EXPECT_EQ(backoff.delay(), TxBackoff::kInitial);
  EXPECT_TRUE(backoff.ready(t0));
}

}  // namespace
}  // namespace plantar::can
