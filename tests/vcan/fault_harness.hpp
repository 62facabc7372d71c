// What the fault tests on vcan share (vcan_faults.cpp, vcan_sensor_faults.cpp): checks that count
// failures, the independent raw-socket record of what the buses carried, frame classification,
// the operator's repeated requests, and the check that the daemon's candump logs hold every
// frame the bus carried.
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "plantar/can/candump_log.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/can/socketcan.hpp"
#include "plantar/cli/robot_client.hpp"

namespace plantar::vcan {

inline int g_fault_failures = 0;
inline void fault_check(const char* program, bool ok, const std::string& what) {
  std::printf("%s: %s: %s\n", program, ok ? "ok" : "FAILED", what.c_str());
  std::fflush(stdout);
  if (!ok) ++g_fault_failures;
}

inline std::int64_t wall_ns() {  // realtime, as the kernel's frame stamps and the daemon's
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
inline double ms(std::int64_t ns) {
  return static_cast<double>(ns) / 1e6;
}

struct Sniffed {
  std::string interface_name;
  can::TimedFrame frame;
};

// Every frame on the given interfaces (CAN FD too), from a thread of its own, with the kernel's
// timestamps. batch_ms > 0: after each read the thread lets frames gather that long (the socket
// buffers hold seconds of them; the kernel stamps them on arrival) - a wake-up per frame costs
// User-Mode Linux, one CPU at ~60 us per system call, a share of the CPU the daemon under test
// needs; 0: it reads as frames come.
class Sniffer {
 public:
  Sniffer(const std::vector<std::string>& interfaces, std::string name, int batch_ms = 0)
      : name_(std::move(name)), batch_ms_(batch_ms) {
    for (const std::string& i : interfaces) {
      can::SocketCanOptions o;
      o.error_frames = false;
      o.max_frames_per_receive = std::size_t{1} << 24;  // a read drains the socket
      buses_.push_back(std::make_unique<can::SocketCanBus>(i, o));
      auto& bus = *buses_.back();
      bus.on_frame([this, i](const can::TimedFrame& f) {
        std::lock_guard<std::mutex> lock(mutex_);
        frames_.push_back({i, f});
      });
      if (bus.open()) throw std::runtime_error("sniffer: cannot open " + i);
      // Past rmem_max (root inside User-Mode Linux): the sniffer must not drop what it checks.
      const int bytes = 16 << 20;
      setsockopt(bus.fd(), SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes);
    }
    thread_ = std::thread([this] { run(); });
  }
  ~Sniffer() { stop(); }
  Sniffer(const Sniffer&) = delete;
  Sniffer& operator=(const Sniffer&) = delete;
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // Everything seen so far, up to this call: it waits (at most 2 s) for a read of every bus that
  // started after it. What arrived since the last call is moved over: the reader thread never
  // waits for a copy.
  const std::vector<Sniffed>& frames() {
    const std::uint64_t after = passes_.load() + 1;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (!stop_ && passes_.load() <= after && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::vector<Sniffed> fresh;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fresh.swap(frames_);
    }
    seen_.insert(seen_.end(), std::make_move_iterator(fresh.begin()),
                 std::make_move_iterator(fresh.end()));
    std::printf("%s: sniffer: %zu frames so far\n", name_.c_str(), seen_.size());
    return seen_;
  }
  std::uint64_t kernel_drops() const {  // after stop()
    std::uint64_t n = 0;
    for (const auto& b : buses_) n += b->stats().rx_kernel_drops;
    return n;
  }

 private:
  void run() {
    std::vector<pollfd> fds;
    for (auto& b : buses_) fds.push_back({b->fd(), POLLIN, 0});
    while (!stop_) {
      if (poll(fds.data(), fds.size(), 20) > 0)
        for (auto& b : buses_) b->receive_all();
      ++passes_;
      if (batch_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(batch_ms_));
    }
  }
  std::string name_;
  int batch_ms_;
  std::vector<std::unique_ptr<can::SocketCanBus>> buses_;
  std::mutex mutex_;
  std::vector<Sniffed> frames_;  // the reader's, under mutex_
  std::vector<Sniffed> seen_;    // the caller's
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> passes_{0};  // reads of every bus done
  std::thread thread_;
};

inline std::uint32_t base_of(const can::Frame& f) {
  return f.id & ~can::kNodeIdMask;
}
inline int node_of(const can::Frame& f) {
  return static_cast<int>(f.id & can::kNodeIdMask);
}
inline bool from_motor_driver(const can::Frame& f, int id) {  // a frame motor driver `id` sends
  const std::uint32_t b = base_of(f);
  return node_of(f) == id &&
         (b == can::Heartbeat::kInfo.base_id || b == can::MotorFeedback::kInfo.base_id ||
          b == can::MotorStatus::kInfo.base_id || b == can::ParamResponse::kInfo.base_id);
}

// A number of the daemon's summary JSON; -1 when the key is missing.
inline long json_number(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\": ");
  return at == std::string::npos ? -1 : std::atol(text.c_str() + at + key.size() + 4);
}

// An operator's request (NodeControl through the daemon: 1 enable, 4 fault reset) to node `id`,
// again every 0.5 s until `done` (at most 5 s): the daemon forwards a request once, and one frame
// on a faulty link can be lost, or the drive refuse it while its fault persists - the operator
// sees it did not take and asks again.
inline bool operator_until(cli::RobotClient& client, const std::string& bus, int id, int command,
                           const std::function<bool()>& done) {
  auto next = std::chrono::steady_clock::now();
  return client.wait(
      [&] {
        if (std::chrono::steady_clock::now() >= next) {
          client.request(bus, id, command, 0);  // no wait: the health shows whether it took
          next += std::chrono::milliseconds(500);
        }
        return done();
      },
      5);
}

// Ends a run: the daemon with SIGTERM (returns whether it exited with 0), then, once its last
// frames are on the bus, the sniffer and the boards.
inline bool stop_run(pid_t daemon, const std::map<int, pid_t>& boards, cli::RobotClient& client,
                     Sniffer& sniffer) {
  kill(daemon, SIGTERM);
  int status = 0;
  waitpid(daemon, &status, 0);
  client.wait([] { return false; }, 0.2);
  sniffer.stop();
  for (const auto& [id, pid] : boards) kill(pid, SIGTERM);
  for (const auto& [id, pid] : boards) waitpid(pid, nullptr, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

struct LogComparison {
  long compared = 0;  // sniffed frames in the compared span
  long missing = 0;   // of those, not in the logs
};

// Every frame the sniffer saw at a time `compared(t_ns)` accepts must be in `logged` (the
// daemon's candump records; multisets of interface, id, length and data).
inline LogComparison compare_with_logs(const std::vector<Sniffed>& seen,
                                       const std::vector<const std::vector<can::LogRecord>*>& logs,
                                       const std::function<bool(std::int64_t)>& compared) {
  using Key = std::tuple<std::string, std::uint32_t, std::uint8_t, std::string>;
  const auto key_of = [](const std::string& i, const can::Frame& f) {
    return Key{i, f.id, f.length,
               std::string(reinterpret_cast<const char*>(f.data.data()), f.length)};
  };
  std::map<Key, long> logged;
  for (const auto* run : logs)
    for (const can::LogRecord& r : *run) ++logged[key_of(r.interface_name, r.frame.frame)];
  LogComparison c;
  for (const Sniffed& s : seen) {
    if (!compared(s.frame.timestamp_ns)) continue;
    ++c.compared;
    if (--logged[key_of(s.interface_name, s.frame.frame)] < 0) ++c.missing;
  }
  return c;
}

}  // namespace plantar::vcan
