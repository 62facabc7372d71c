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
  tx.on_link_change([&](LinkState s) {
    tx_events.push_back(s);
    std::printf("tx link %s\n", std::string(to_string(s)).c_str());
  });
  rx.on_link_change([&](LinkState s) {
    rx_events.push_back(s);
    std::printf("rx link %s\n", std::string(to_string(s)).c_str());
  });
  std::int64_t up_again_ns = 0;
  std::uint64_t received_before = 0, received_after = 0;
  rx.on_frame([&](const TimedFrame&) { (up_again_ns != 0 ? received_after : received_before)++; });
  CanEventLoop loop;
  VCAN_CHECK(!loop.add(tx));
  VCAN_CHECK(!loop.add(rx));

  // Phases by iteration count, not by time: the result must not depend on how fast the
  // kernel (UML on a loaded machine) runs. Each iteration sends one frame and polls 1 ms.
  constexpr int kPhase = 300;
  std::uint64_t iterations = 0, link_down_results = 0;
  std::uint8_t counter = 0;
  for (int i = 0; i < 3 * kPhase; ++i) {
    if (i == kPhase) VCAN_CHECK_EQ(run({"ip", "link", "set", "vcan0", "down"}), 0);
    if (i == 2 * kPhase) {
      VCAN_CHECK_EQ(run({"ip", "link", "set", "vcan0", "up"}), 0);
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
  for (int i = 0; i < 50; ++i) loop.run_once(std::chrono::milliseconds(1));  // drain, link check
  std::printf(
      "iterations %llu, received before/after up %llu/%llu, sends refused while down %llu\n",
      static_cast<unsigned long long>(iterations), static_cast<unsigned long long>(received_before),
      static_cast<unsigned long long>(received_after),
      static_cast<unsigned long long>(link_down_results));
  VCAN_CHECK(tx_events.size() >= 2 && tx_events.front() == LinkState::kDown &&
             tx_events.back() == LinkState::kUp);
  VCAN_CHECK(rx_events.size() >= 2 && rx_events.front() == LinkState::kDown &&
             rx_events.back() == LinkState::kUp);
  VCAN_CHECK(link_down_results >= kPhase - 2);  // sends while down are refused, not queued
  VCAN_CHECK(received_before >= kPhase - 2);
  VCAN_CHECK(received_after >= kPhase - 2);  // traffic resumed on the same sockets
  VCAN_CHECK_EQ(iterations, 3U * kPhase);    // the loop kept running throughout
  VCAN_CHECK_EQ(tx.stats().tx_dropped_link_down, link_down_results);
  VCAN_CHECK(tx.link_state() == LinkState::kUp && rx.link_state() == LinkState::kUp);
  return finish("vcan_link");
}
