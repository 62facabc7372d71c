// Sender -> receiver latency on vcan at 1 kHz: the sender stamps CLOCK_MONOTONIC (and
// CLOCK_REALTIME) into a 16-byte FD frame; the receiver, blocked in its epoll loop on another
// thread, takes the difference at its frame handler (user -> user) and to the kernel receive
// timestamp SO_TIMESTAMPNS (user -> kernel rx). Prints median/p99 and writes them as JSON.
//   vcan_latency [JSON_PATH] [SAMPLES]
#include <atomic>
#include <cstring>
#include <thread>

#include <plantar/can/socketcan.hpp>

#include "vcan_util.hpp"

using namespace plantar::can;
using namespace plantar::vcan;

int main(int argc, char** argv) {
  const std::string json_path = argc > 1 ? argv[1] : "";
  const int samples = argc > 2 ? std::atoi(argv[2]) : 3000;
  SocketCanBus tx("vcan1");
  SocketCanBus rx("vcan1");
  if (tx.open() || rx.open()) return 2;
  std::vector<double> user_us, kernel_us;
  user_us.reserve(static_cast<std::size_t>(samples));
  kernel_us.reserve(static_cast<std::size_t>(samples));
  rx.on_frame([&](const TimedFrame& f) {
    const std::int64_t now = monotonic_ns();
    std::int64_t sent_mono = 0, sent_real = 0;
    std::memcpy(&sent_mono, f.frame.data.data(), 8);
    std::memcpy(&sent_real, f.frame.data.data() + 8, 8);
    user_us.push_back(static_cast<double>(now - sent_mono) / 1e3);
    kernel_us.push_back(static_cast<double>(f.timestamp_ns - sent_real) / 1e3);
  });
  std::atomic<bool> stop{false};
  std::thread receiver([&] {
    CanEventLoop loop;
    if (loop.add(rx)) return;
    while (!stop.load()) loop.run_once(std::chrono::milliseconds(20));
  });
  sleep_ms(50);
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  for (int i = 0; i < samples; ++i) {
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    Frame frame;
    frame.id = 0x100 | 7;
    frame.fd = true;
    frame.bit_rate_switch = true;
    frame.length = 16;
    const std::int64_t mono = monotonic_ns();
    const std::int64_t real = realtime_ns();
    std::memcpy(frame.data.data(), &mono, 8);
    std::memcpy(frame.data.data() + 8, &real, 8);
    VCAN_CHECK(tx.send(frame) == SendResult::kSent);
  }
  sleep_ms(100);
  stop = true;
  receiver.join();
  VCAN_CHECK_EQ(user_us.size(), static_cast<std::size_t>(samples));
  const double median = percentile(user_us, 0.5), p99 = percentile(user_us, 0.99);
  const double k_median = percentile(kernel_us, 0.5), k_p99 = percentile(kernel_us, 0.99);
  const bool in_uml = std::getenv("PLANTAR_IN_UML") != nullptr;
  std::printf(
      "vcan latency at 1 kHz over %zu frames (%s): sender -> receiver handler median %.1f us, p99 "
      "%.1f us; "
      "sender -> kernel rx timestamp median %.1f us, p99 %.1f us\n",
      user_us.size(), in_uml ? "User-Mode Linux" : "native vcan", median, p99, k_median, k_p99);
  if (!json_path.empty()) {
    if (std::FILE* f = std::fopen(json_path.c_str(), "w")) {
      std::fprintf(f,
                   "{\"samples\": %zu, \"rate_hz\": 1000, \"latency_median_us\": %.2f, "
                   "\"latency_p99_us\": %.2f, "
                   "\"kernel_rx_median_us\": %.2f, \"kernel_rx_p99_us\": %.2f, \"in_uml\": %s}\n",
                   user_us.size(), median, p99, k_median, k_p99, in_uml ? "true" : "false");
      std::fclose(f);
    }
  }
  return finish("vcan_latency");
}
