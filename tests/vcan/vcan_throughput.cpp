// 10 000 frames/s for 10 s on vcan0: every frame arrives (no kernel drop, contiguous sequence)
// and every frame is in the candump-format log the receiver writes.
//   vcan_throughput LOG_PATH [JSON_PATH] [SECONDS]
#include <array>
#include <atomic>
#include <cstring>
#include <thread>

#include <plantar/can/candump_log.hpp>
#include <plantar/can/socketcan.hpp>

#include "vcan_util.hpp"

using namespace plantar::can;
using namespace plantar::vcan;

int main(int argc, char** argv) {
  const std::string log_path = argc > 1 ? argv[1] : "can_throughput.log";
  const std::string json_path = argc > 2 ? argv[2] : "";
  const int seconds = argc > 3 ? std::atoi(argv[3]) : 10;
  constexpr int kRateHz = 10'000;
  constexpr int kPerTick = 10;  // 10 frames per 1 ms tick
  const std::uint32_t total = static_cast<std::uint32_t>(kRateHz * seconds);

  SocketCanOptions rx_options;
  rx_options.receive_buffer_bytes = 4 << 20;
  SocketCanBus rx("vcan0", rx_options);
  SocketCanBus tx("vcan0");
  if (rx.open() || tx.open()) return 2;
  LogWriter log;
  if (!log.open(log_path)) return 2;
  std::atomic<std::uint32_t> received{0};
  rx.on_frame([&](const TimedFrame& f) {
    log.write(f, "vcan0");
    received.fetch_add(1, std::memory_order_relaxed);
  });

  std::atomic<bool> sender_done{false};
  std::thread receiver([&] {
    CanEventLoop loop;
    if (loop.add(rx)) return;
    const std::int64_t deadline = monotonic_ns() + std::int64_t{seconds * 4 + 20} * 1'000'000'000;
    while (received.load() < total && monotonic_ns() < deadline)
      loop.run_once(std::chrono::milliseconds(5));
  });

  const std::int64_t start = monotonic_ns();
  std::uint32_t seq = 0;
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  while (seq < total) {
    // Absolute 1 ms ticks: a late tick is made up by the following ones, the rate holds.
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    std::array<Frame, kPerTick> batch{};
    std::size_t n = 0;
    for (; n < batch.size() && seq < total; ++n, ++seq) {
      batch[n].id = 0x123;
      batch[n].length = 8;
      std::memcpy(batch[n].data.data(), &seq, sizeof(seq));
    }
    tx.send_batch(batch.data(), n);  // what the kernel does not take now is queued, in order
    tx.flush();
  }
  while (tx.has_pending_tx()) tx.flush();
  const double send_s = static_cast<double>(monotonic_ns() - start) / 1e9;
  sender_done = true;
  receiver.join();
  log.close();

  const LogReadResult back = read_log_file(log_path);
  std::uint32_t expected_seq = 0, out_of_order = 0;
  for (const LogRecord& r : back.records) {
    std::uint32_t s = 0;
    std::memcpy(&s, r.frame.frame.data.data(), sizeof(s));
    if (s != expected_seq) ++out_of_order;
    expected_seq = s + 1;
  }
  std::printf(
      "sent %u frames in %.2f s (%.0f frames/s), received %u, kernel drops %llu, tx congestion "
      "%llu, "
      "log lines %zu, log errors %zu, sequence breaks %u\n",
      seq, send_s, seq / send_s, received.load(),
      static_cast<unsigned long long>(rx.stats().rx_kernel_drops),
      static_cast<unsigned long long>(tx.stats().tx_congestion), back.records.size(),
      back.errors.size(), out_of_order);
  VCAN_CHECK_EQ(received.load(), total);
  VCAN_CHECK_EQ(rx.stats().rx_kernel_drops, 0U);
  VCAN_CHECK_EQ(
      tx.stats().tx_dropped_queue_full + tx.stats().tx_dropped_link_down + tx.stats().tx_invalid,
      0U);
  VCAN_CHECK_EQ(back.records.size(), static_cast<std::size_t>(total));
  VCAN_CHECK_EQ(back.errors.size(), 0U);
  VCAN_CHECK_EQ(out_of_order, 0U);
  // The achieved rate is a measurement (reported in the JSON), not a pass criterion: a timed
  // assertion would fail on a loaded machine without anything being wrong.
  if (send_s > seconds * 1.1) {
    std::printf("note: offered 10 000 frames/s but the sender needed %.2f s (machine busy)\n",
                send_s);
  }
  if (!json_path.empty()) {
    if (std::FILE* f = std::fopen(json_path.c_str(), "w")) {
      std::fprintf(f,
                   "{\"frames\": %u, \"seconds\": %.3f, \"frames_per_s\": %.1f, \"received\": %u, "
                   "\"lost\": %u, "
                   "\"log_lines\": %zu, \"in_uml\": %s}\n",
                   seq, send_s, seq / send_s, received.load(), total - received.load(),
                   back.records.size(), std::getenv("PLANTAR_IN_UML") ? "true" : "false");
      std::fclose(f);
    }
  }
  std::remove(log_path.c_str());
  return finish("vcan_throughput");
}
