// SocketCAN raw transport (Linux): classic + FD frames, receive filters, error frames with
// bus-state tracking, kernel timestamps (SO_TIMESTAMPNS), kernel drop counter (SO_RXQ_OVFL),
// non-blocking I/O for an epoll loop, ENOBUFS back-off with a bounded TX queue, and survival
// of the interface going down and up (the socket stays bound; the link state is reported).
#pragma once

#include <sys/socket.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include <plantar/can/error_frame.hpp>
#include <plantar/can/timed_frame.hpp>

namespace plantar::can {

struct RxFilter {
  std::uint32_t id;     // as can_id (may carry kEffFlag)
  std::uint32_t mask;   // as can_mask
  bool invert = false;  // CAN_INV_FILTER: pass what does not match
};

struct SocketCanOptions {
  bool fd_frames = true;              // CAN_RAW_FD_FRAMES (needs MTU 72 to send FD)
  bool error_frames = true;           // CAN_RAW_ERR_FILTER = all error classes
  bool receive_own_messages = false;  // CAN_RAW_RECV_OWN_MSGS
  std::vector<RxFilter> filters;      // empty: receive everything
  int receive_buffer_bytes = 1 << 20;
  std::size_t tx_queue_capacity = 1024;
  std::size_t max_frames_per_receive = 256;  // per receive_all() call
};

enum class LinkState : std::uint8_t { kUp, kDown, kGone };
std::string_view to_string(LinkState state) noexcept;

enum class SendResult : std::uint8_t {
  kSent,       // handed to the kernel
  kQueued,     // kernel queue full (ENOBUFS/EAGAIN): queued, retried after a back-off
  kQueueFull,  // TX queue full as well: dropped and counted
  kLinkDown,   // interface down: dropped (stale commands must not go out later) and counted
  kInvalid,    // frame the interface cannot carry (e.g. FD on MTU 16), counted
};

// Exponential back-off after ENOBUFS: 50 us doubling up to 10 ms, reset by a successful send.
class TxBackoff {
 public:
  using Clock = std::chrono::steady_clock;
  void on_congestion(Clock::time_point now) noexcept;
  void on_success() noexcept {
    delay_ = kInitial;
    retry_at_ = {};
  }
  bool ready(Clock::time_point now) const noexcept { return now >= retry_at_; }
  Clock::time_point retry_at() const noexcept { return retry_at_; }
  std::chrono::microseconds delay() const noexcept { return delay_; }

  static constexpr std::chrono::microseconds kInitial{50};
  static constexpr std::chrono::microseconds kMax{10'000};

 private:
  std::chrono::microseconds delay_ = kInitial;
  Clock::time_point retry_at_{};
};

struct BusStats {
  std::uint64_t rx_frames = 0;
  std::uint64_t rx_error_frames = 0;
  std::uint64_t rx_kernel_drops = 0;  // SO_RXQ_OVFL: frames the socket queue overflowed
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_congestion = 0;  // ENOBUFS / EAGAIN events
  std::uint64_t tx_dropped_queue_full = 0;
  std::uint64_t tx_dropped_link_down = 0;
  std::uint64_t tx_invalid = 0;
  std::uint64_t link_down_events = 0;
  std::uint64_t link_up_events = 0;
};

class SocketCanBus {
 public:
  using FrameHandler = std::function<void(const TimedFrame&)>;
  using LinkHandler = std::function<void(LinkState)>;
  using BusStateHandler = std::function<void(BusState, const ErrorFrameInfo&)>;

  explicit SocketCanBus(std::string interface_name, SocketCanOptions options = {});
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  std::error_code open();
  void close() noexcept;
  int fd() const noexcept { return fd_; }
  const std::string& interface_name() const noexcept { return interface_name_; }

  void on_frame(FrameHandler handler) { on_frame_ = std::move(handler); }
  void on_link_change(LinkHandler handler) { on_link_ = std::move(handler); }
  void on_bus_state(BusStateHandler handler) { on_bus_state_ = std::move(handler); }

  std::error_code set_filters(const std::vector<RxFilter>& filters);

  SendResult send(const Frame& frame);
  // Sends frames with one sendmmsg() call (syscalls are the cost at high rates); returns how
  // many the kernel took. The rest is handled frame by frame like send() (queue / drop).
  std::size_t send_batch(const Frame* frames, std::size_t count);
  // Retries queued frames once the back-off has passed; true when the queue is empty.
  bool flush();
  bool has_pending_tx() const noexcept { return tx_count_ > 0; }
  TxBackoff::Clock::time_point next_retry() const noexcept { return backoff_.retry_at(); }

  // Reads every frame waiting on the socket (non-blocking), dispatching to the handlers.
  std::size_t receive_all();

  // Re-reads the interface flags (cheap ioctl); reports a change through the link handler.
  void check_link();

  LinkState link_state() const noexcept { return link_; }
  BusState bus_state() const noexcept { return bus_state_; }
  const BusStats& stats() const noexcept { return stats_; }
  int mtu() const noexcept { return mtu_; }

 private:
  std::error_code open_socket();
  bool write_now(const Frame& frame, int& error);
  void handle_received(const TimedFrame& frame);
  std::int64_t read_control(::msghdr& message);
  void set_link(LinkState state);
  void handle_socket_error(int error);
  bool enqueue(const Frame& frame);

  std::string interface_name_;
  SocketCanOptions options_;
  int fd_ = -1;
  int interface_index_ = 0;
  int mtu_ = 0;
  LinkState link_ = LinkState::kDown;
  BusState bus_state_ = BusState::kErrorActive;
  BusStats stats_{};
  std::uint32_t last_drop_count_ = 0;
  TxBackoff backoff_{};
  std::vector<Frame> tx_ring_;
  std::size_t tx_head_ = 0;
  std::size_t tx_count_ = 0;
  FrameHandler on_frame_;
  LinkHandler on_link_;
  BusStateHandler on_bus_state_;
};

// Minimal epoll loop: buses register their fds; run_once waits for input, the next TX retry or
// the next link check, whichever comes first.
class CanEventLoop {
 public:
  CanEventLoop();
  ~CanEventLoop();
  CanEventLoop(const CanEventLoop&) = delete;
  CanEventLoop& operator=(const CanEventLoop&) = delete;

  std::error_code add(SocketCanBus& bus);
  // One iteration; returns the number of frames received.
  std::size_t run_once(std::chrono::milliseconds max_wait);
  // The same with a microsecond wait (epoll_pwait2): for loops that keep a sub-millisecond tick.
  std::size_t run_once_us(std::chrono::microseconds max_wait);
  // The same with the caller's reading of the clock: in User-Mode Linux every clock read is a
  // system call of ~70 us, so a 1 kHz loop reads it once per iteration and passes it on.
  std::size_t run_once_us(std::chrono::microseconds max_wait,
                          std::chrono::steady_clock::time_point now);
  // Runs until `until()` returns true (checked after each iteration).
  void run(const std::function<bool()>& until,
           std::chrono::milliseconds max_wait = std::chrono::milliseconds{10});

  static constexpr std::chrono::milliseconds kLinkCheckPeriod{20};

 private:
  int epoll_fd_ = -1;
  std::vector<SocketCanBus*> buses_;
  std::chrono::steady_clock::time_point next_link_check_{};
  bool have_pwait2_ = true;
};

}  // namespace plantar::can
