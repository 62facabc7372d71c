// E2E over vcan: a MotorFeedback stream with injected corrupted, repeated, dropped frames, a
// counter jump and a silent (stale) sender; the receiver's state machine must see each one.
#include <plantar/can/e2e.hpp>
#include <plantar/can/messages.hpp>
#include <plantar/can/socketcan.hpp>

#include "vcan_util.hpp"

using namespace plantar::can;
using namespace plantar::vcan;

int main() {
  SocketCanBus tx("vcan0");
  SocketCanBus rx("vcan0");
  if (tx.open() || rx.open()) return 2;
  E2eReceiver receiver(E2eConfig{2, 5000});
  std::uint64_t valid_frames = 0;
  std::uint64_t last_rx_us = 0;
  rx.on_frame([&](const TimedFrame& f) {
    last_rx_us = static_cast<std::uint64_t>(f.timestamp_ns / 1000);
    const E2eStatus s = receiver.on_frame(f.frame, last_rx_us);
    if (s != E2eStatus::kCrcError) ++valid_frames;
  });
  CanEventLoop loop;
  VCAN_CHECK(!loop.add(rx));

  const auto is = [](int i, std::initializer_list<int> set) {
    return std::find(set.begin(), set.end(), i) != set.end();
  };
  std::uint8_t counter = 0;
  Frame previous;
  int sent = 0;
  for (int i = 0; i < 400; ++i) {
    MotorFeedback fb;
    fb.position_rad = 0.001F * static_cast<float>(i);
    Frame frame;
    if (is(i, {140, 180})) {  // dropped: the counter moves on, nothing is sent
      counter = static_cast<std::uint8_t>((counter + 1) % 16);
      continue;
    }
    if (is(i, {300})) counter = static_cast<std::uint8_t>((counter + 4) % 16);  // 4 lost at once
    if (is(i, {220, 260})) {
      frame = previous;  // repeated: the same frame again
    } else {
      fb.alive_counter = counter;
      counter = static_cast<std::uint8_t>((counter + 1) % 16);
      VCAN_CHECK(encode(fb, frame, 9).ok());
      previous = frame;
      if (is(i, {20, 60, 100})) frame.data[5] ^= 0x08;  // corrupted on the wire
    }
    VCAN_CHECK(tx.send(frame) == SendResult::kSent);
    ++sent;
    sleep_ms(1);
    loop.run_once(std::chrono::milliseconds(0));
  }
  for (int i = 0; i < 20; ++i) loop.run_once(std::chrono::milliseconds(1));
  // Stale: the sender has gone quiet; the periodic check times out once.
  sleep_ms(10);
  const auto now_us = static_cast<std::uint64_t>(realtime_ns() / 1000);
  VCAN_CHECK(receiver.poll(now_us) == E2eStatus::kTimeout);
  VCAN_CHECK(receiver.poll(now_us + 1000) == E2eStatus::kTimeout);

  const E2eCounters& c = receiver.counters();
  std::printf(
      "sent %d: ok %u, ok_some_lost %u, lost %u, repeated %u, wrong_sequence %u, crc_error %u, "
      "timeout %u\n",
      sent, c.ok, c.ok_some_lost, c.lost_frames, c.repeated, c.wrong_sequence, c.crc_error,
      c.timeout);
  VCAN_CHECK_EQ(c.crc_error, 3U);
  VCAN_CHECK_EQ(c.repeated, 2U);
  VCAN_CHECK_EQ(c.ok_some_lost, 5U);  // 2 dropped + 3 corrupted (a corrupted frame is a lost one)
  VCAN_CHECK_EQ(c.wrong_sequence, 1U);
  VCAN_CHECK_EQ(c.lost_frames, 2U + 3U + 4U);
  VCAN_CHECK_EQ(c.timeout, 1U);
  VCAN_CHECK_EQ(c.ok + c.ok_some_lost + c.repeated + c.wrong_sequence, valid_frames);
  VCAN_CHECK_EQ(valid_frames + c.crc_error, static_cast<std::uint64_t>(sent));
  return finish("vcan_e2e");
}
