// `ip link set vcan0 down` during 1 kHz traffic: the transport reports it, keeps running, and
// resumes when the link is up again.
#include <plantar/can/messages.hpp>
#include <plantar/can/socketcan.hpp>

#include "vcan_util.hpp"

using namespace plantar::can;
using namespace plantar::vcan;

int main() {
  SocketCanBus tx("vcan0");
  SocketCanBus rx("vcan0");
  if (tx.open() || rx.open()) return 2;
  std::vector<LinkState> tx_events, rx_events;
  tx.on_link_change([&](LinkState s) { tx_events.push_back(s); std::printf("tx link %s\n", std::string(to_string(s)).c_str()); });
  rx.on_link_change([&](LinkState s) { rx_events.push_back(s); std::printf("rx link %s\n", std::string(to_string(s)).c_str()); });
  std::int64_t up_again_ns = 0;
  std::uint64_t received_before = 0, received_after = 0;
  rx.on_frame([&](const TimedFrame&) { (up_again_ns != 0 ? received_after : received_before)++; });
  CanEventLoop loop;
  VCAN_CHECK(!loop.add(tx));
  VCAN_CHECK(!loop.add(rx));

  const std::int64_t start = monotonic_ns();
  bool downed = false, upped = false;
  std::uint64_t iterations = 0, link_down_results = 0;
  std::uint8_t counter = 0;
  while (monotonic_ns() - start < 1'200'000'000) {
    const std::int64_t t_ms = (monotonic_ns() - start) / 1'000'000;
    if (!downed && t_ms >= 300) {
      VCAN_CHECK_EQ(run({"ip", "link", "set", "vcan0", "down"}), 0);
      downed = true;
    }
    if (!upped && t_ms >= 700) {
      VCAN_CHECK_EQ(run({"ip", "link", "set", "vcan0", "up"}), 0);
      upped = true;
      up_again_ns = monotonic_ns();
    }
    MotorFeedback fb;
    fb.alive_counter = counter;
    counter = static_cast<std::uint8_t>((counter + 1) % 16);
    Frame frame;
    (void)encode(fb, frame, 1);
    if (tx.send(frame) == SendResult::kLinkDown) ++link_down_results;
    loop.run_once(std::chrono::milliseconds(1));
    ++iterations;
  }
  std::printf("iterations %llu, received before/after up %llu/%llu, sends refused while down %llu\n",
              static_cast<unsigned long long>(iterations), static_cast<unsigned long long>(received_before),
              static_cast<unsigned long long>(received_after), static_cast<unsigned long long>(link_down_results));
  VCAN_CHECK(tx_events.size() >= 2 && tx_events.front() == LinkState::kDown && tx_events.back() == LinkState::kUp);
  VCAN_CHECK(rx_events.size() >= 2 && rx_events.front() == LinkState::kDown && rx_events.back() == LinkState::kUp);
  VCAN_CHECK(link_down_results > 50);      // the ~400 ms of sends while down were refused, not queued
  VCAN_CHECK(received_before > 100);
  VCAN_CHECK(received_after > 100);        // traffic resumed on the same sockets
  VCAN_CHECK(iterations > 400);            // the loop never stalled (1 ms waits; UML sleeps ~1.5 ms)
  VCAN_CHECK_EQ(tx.stats().tx_dropped_link_down, link_down_results);
  VCAN_CHECK(tx.link_state() == LinkState::kUp && rx.link_state() == LinkState::kUp);
  return finish("vcan_link");
}
