#include <plantar/can/socketcan.hpp>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

namespace plantar::can {

std::string_view to_string(LinkState state) noexcept {
  switch (state) {
    case LinkState::kUp:
      return "up";
    case LinkState::kDown:
      return "down";
    case LinkState::kGone:
      return "gone";
  }
  return "?";
}

void TxBackoff::on_congestion(Clock::time_point now) noexcept {
  retry_at_ = now + delay_;
  delay_ = std::min(delay_ * 2, kMax);
}

namespace {

std::error_code last_error() {
  return {errno, std::generic_category()};
}

template <typename T>
bool set_option(int fd, int level, int name, const T& value) {
  return ::setsockopt(fd, level, name, &value, sizeof(value)) == 0;
}

bool copy_interface_name(ifreq& request, const std::string& name) {
  if (name.size() >= IFNAMSIZ) return false;
  std::memset(&request, 0, sizeof(request));
  std::memcpy(request.ifr_name, name.c_str(), name.size() + 1);
  return true;
}

// Linux frame from the codec's frame; false when the payload length cannot be sent.
bool to_linux(const Frame& frame, canfd_frame& out, std::size_t& bytes) {
  std::memset(&out, 0, sizeof(out));
  out.can_id = frame.id;
  if (frame.fd) {
    if (!is_valid_fd_length(frame.length)) return false;
    out.len = frame.length;
    out.flags = frame.bit_rate_switch ? CANFD_BRS : 0;
    bytes = CANFD_MTU;
  } else {
    if (frame.length > CAN_MAX_DLEN) return false;
    out.len = frame.length;
    bytes = CAN_MTU;
  }
  std::memcpy(out.data, frame.data.data(), frame.length);
  return true;
}

TimedFrame from_linux(const canfd_frame& in, bool fd, std::int64_t timestamp_ns) {
  TimedFrame timed;
  timed.frame.id = in.can_id;
  timed.frame.fd = fd;
  timed.frame.length = std::min<std::uint8_t>(in.len, fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
  timed.frame.bit_rate_switch = fd && (in.flags & CANFD_BRS) != 0;
  timed.fd_flags = fd ? in.flags : 0;
  timed.timestamp_ns = timestamp_ns;
  std::memcpy(timed.frame.data.data(), in.data, timed.frame.length);
  return timed;
}

}  // namespace

SocketCanBus::SocketCanBus(std::string interface_name, SocketCanOptions options)
    : interface_name_(std::move(interface_name)),
      options_(std::move(options)),
      tx_ring_(std::max<std::size_t>(options_.tx_queue_capacity, 1)) {}

SocketCanBus::~SocketCanBus() {
  close();
}

void SocketCanBus::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::error_code SocketCanBus::open() {
  if (const std::error_code error = open_socket()) return error;
  check_link();
  return {};
}

std::error_code SocketCanBus::open_socket() {
  close();
  const unsigned index = ::if_nametoindex(interface_name_.c_str());
  if (index == 0) return last_error();
  interface_index_ = static_cast<int>(index);
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) return last_error();
  const int on = 1;
  const can_err_mask_t error_mask = options_.error_frames ? CAN_ERR_MASK : 0U;
  bool ok = set_option(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, error_mask) &&
            set_option(fd_, SOL_SOCKET, SO_TIMESTAMPNS, on) &&
            set_option(fd_, SOL_SOCKET, SO_RXQ_OVFL, on);
  if (options_.fd_frames) ok = ok && set_option(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, on);
  if (options_.receive_own_messages)
    ok = ok && set_option(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, on);
  // SO_RCVBUFFORCE passes rmem_max when privileged; fall back to the capped SO_RCVBUF.
  if (!set_option(fd_, SOL_SOCKET, SO_RCVBUFFORCE, options_.receive_buffer_bytes)) {
    (void)set_option(fd_, SOL_SOCKET, SO_RCVBUF, options_.receive_buffer_bytes);
  }
  if (!ok) {
    const std::error_code error = last_error();
    close();
    return error;
  }
  if (const std::error_code error = set_filters(options_.filters)) {
    close();
    return error;
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = interface_index_;
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const std::error_code error = last_error();
    close();
    return error;
  }
  return {};
}

std::error_code SocketCanBus::set_filters(const std::vector<RxFilter>& filters) {
  options_.filters = filters;
  if (fd_ < 0) return {};
  std::vector<can_filter> linux_filters;
  for (const RxFilter& f : filters) {
    linux_filters.push_back({f.invert ? (f.id | CAN_INV_FILTER) : f.id, f.mask});
  }
  if (linux_filters.empty()) linux_filters.push_back({0, 0});  // pass everything
  const auto size = static_cast<socklen_t>(linux_filters.size() * sizeof(can_filter));
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, linux_filters.data(), size) != 0) {
    return last_error();
  }
  return {};
}

bool SocketCanBus::write_now(const Frame& frame, int& error) {
  canfd_frame linux_frame;
  std::size_t bytes = 0;
  if (!to_linux(frame, linux_frame, bytes)) {
    error = EINVAL;
    return false;
  }
  const ssize_t written = ::write(fd_, &linux_frame, bytes);
  if (written == static_cast<ssize_t>(bytes)) return true;
  error = written < 0 ? errno : EIO;
  return false;
}

bool SocketCanBus::enqueue(const Frame& frame) {
  if (tx_count_ == tx_ring_.size()) {
    ++stats_.tx_dropped_queue_full;
    return false;
  }
  tx_ring_[(tx_head_ + tx_count_) % tx_ring_.size()] = frame;
  ++tx_count_;
  return true;
}

SendResult SocketCanBus::send(const Frame& frame) {
  if (fd_ < 0) {
    ++stats_.tx_dropped_link_down;
    return SendResult::kLinkDown;
  }
  if (tx_count_ > 0) {  // keep the order: behind what is already waiting
    if (!enqueue(frame)) return SendResult::kQueueFull;
    flush();
    return SendResult::kQueued;
  }
  int error = 0;
  if (write_now(frame, error)) {
    ++stats_.tx_frames;
    backoff_.on_success();
    if (link_ != LinkState::kUp) set_link(LinkState::kUp);
    return SendResult::kSent;
  }
  if (error == ENOBUFS || error == EAGAIN) {
    ++stats_.tx_congestion;
    backoff_.on_congestion(TxBackoff::Clock::now());
    return enqueue(frame) ? SendResult::kQueued : SendResult::kQueueFull;
  }
  if (error == ENETDOWN || error == ENODEV || error == ENXIO) {
    ++stats_.tx_dropped_link_down;
    set_link(error == ENETDOWN ? LinkState::kDown : LinkState::kGone);
    return SendResult::kLinkDown;
  }
  ++stats_.tx_invalid;
  return SendResult::kInvalid;
}

std::size_t SocketCanBus::send_batch(const Frame* frames, std::size_t count) {
  constexpr std::size_t kMaxBatch = 64;
  std::size_t done = 0;
  while (done < count && fd_ >= 0 && tx_count_ == 0) {
    const std::size_t n = std::min(kMaxBatch, count - done);
    std::array<canfd_frame, kMaxBatch> linux_frames;
    std::array<iovec, kMaxBatch> io{};
    std::array<mmsghdr, kMaxBatch> messages{};
    std::size_t valid = 0;  // batch the frames up to the first one that cannot be sent
    for (; valid < n; ++valid) {
      std::size_t bytes = 0;
      if (!to_linux(frames[done + valid], linux_frames[valid], bytes)) break;
      io[valid] = {&linux_frames[valid], bytes};
      messages[valid].msg_hdr.msg_iov = &io[valid];
      messages[valid].msg_hdr.msg_iovlen = 1;
    }
    if (valid == 0) break;
    const int sent = ::sendmmsg(fd_, messages.data(), static_cast<unsigned>(valid), MSG_DONTWAIT);
    if (sent <= 0) break;  // the frame-by-frame path below classifies the error
    stats_.tx_frames += static_cast<std::uint64_t>(sent);
    done += static_cast<std::size_t>(sent);
    backoff_.on_success();
    if (static_cast<std::size_t>(sent) < valid) break;
  }
  const std::size_t accepted = done;
  for (; done < count; ++done) send(frames[done]);
  return accepted;
}

bool SocketCanBus::flush() {
  while (tx_count_ > 0) {
    if (!backoff_.ready(TxBackoff::Clock::now())) return false;
    int error = 0;
    if (write_now(tx_ring_[tx_head_], error)) {
      ++stats_.tx_frames;
      backoff_.on_success();
    } else if (error == ENOBUFS || error == EAGAIN) {
      ++stats_.tx_congestion;
      backoff_.on_congestion(TxBackoff::Clock::now());
      return false;
    } else if (error == ENETDOWN || error == ENODEV || error == ENXIO) {
      // Queued frames are stale by the time the link returns: drop them all.
      stats_.tx_dropped_link_down += tx_count_;
      tx_count_ = 0;
      set_link(error == ENETDOWN ? LinkState::kDown : LinkState::kGone);
      return true;
    } else {
      ++stats_.tx_invalid;
    }
    tx_head_ = (tx_head_ + 1) % tx_ring_.size();
    --tx_count_;
  }
  return true;
}

std::size_t SocketCanBus::receive_all() {
  // recvmmsg: up to kBatch frames per syscall, each with its own timestamp / drop counter.
  constexpr std::size_t kBatch = 32;
  constexpr std::size_t kControlBytes =
      CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));
  std::array<canfd_frame, kBatch> linux_frames;
  std::array<iovec, kBatch> io{};
  std::array<mmsghdr, kBatch> messages{};
  alignas(cmsghdr) std::array<std::array<char, kControlBytes>, kBatch> control{};
  std::size_t received = 0;
  while (fd_ >= 0) {
    for (std::size_t i = 0; i < kBatch; ++i) {
      io[i] = {&linux_frames[i], sizeof(canfd_frame)};
      messages[i] = mmsghdr{};
      messages[i].msg_hdr.msg_iov = &io[i];
      messages[i].msg_hdr.msg_iovlen = 1;
      messages[i].msg_hdr.msg_control = control[i].data();
      messages[i].msg_hdr.msg_controllen = kControlBytes;
    }
    const int count = ::recvmmsg(fd_, messages.data(), kBatch, MSG_DONTWAIT, nullptr);
    if (count < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) handle_socket_error(errno);
      break;
    }
    for (int i = 0; i < count; ++i) {
      const auto index = static_cast<std::size_t>(i);
      const std::size_t bytes = messages[index].msg_len;
      if (bytes != CAN_MTU && bytes != CANFD_MTU) continue;  // not a CAN frame: ignore
      handle_received(from_linux(linux_frames[index], bytes == CANFD_MTU,
                                 read_control(messages[index].msg_hdr)));
      ++received;
    }
    if (count > 0 && link_ != LinkState::kUp) set_link(LinkState::kUp);
    if (static_cast<std::size_t>(count) < kBatch) break;
    // Bounded: a busy bus must not keep its reader here while other buses and timers wait
    // (the socket stays readable, so an event loop comes straight back).
    if (received >= options_.max_frames_per_receive) break;
  }
  return received;
}

std::int64_t SocketCanBus::read_control(::msghdr& message) {
  std::int64_t timestamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      timestamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;  // cumulative count of the socket: add the increase
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      stats_.rx_kernel_drops += static_cast<std::uint32_t>(drops - last_drop_count_);
      last_drop_count_ = drops;
    }
  }
  return timestamp_ns;
}

void SocketCanBus::handle_received(const TimedFrame& frame) {
  if (frame.is_error_frame()) {
    ++stats_.rx_error_frames;
    ErrorFrameInfo info;
    if (parse_error_frame(frame.frame, info)) {
      const BusState next = next_bus_state(bus_state_, info);
      if (next != bus_state_) {
        bus_state_ = next;
        if (on_bus_state_) on_bus_state_(next, info);
      }
    }
  } else {
    ++stats_.rx_frames;
  }
  if (on_frame_) on_frame_(frame);
}

void SocketCanBus::handle_socket_error(int error) {
  if (error == ENETDOWN) set_link(LinkState::kDown);
  if (error == ENODEV) set_link(LinkState::kGone);
}

void SocketCanBus::set_link(LinkState state) {
  if (state == link_) return;
  link_ = state;
  if (state == LinkState::kUp) {
    ++stats_.link_up_events;
    bus_state_ = BusState::kErrorActive;  // a restarted link starts error-active
  } else {
    ++stats_.link_down_events;
  }
  if (on_link_) on_link_(state);
}

void SocketCanBus::check_link() {
  ifreq request{};
  if (!copy_interface_name(request, interface_name_)) return;
  const int probe = fd_ >= 0 ? fd_ : ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (probe < 0) return;
  const bool exists = ::ioctl(probe, SIOCGIFFLAGS, &request) == 0;
  const bool up =
      exists && (request.ifr_flags & IFF_UP) != 0 && (request.ifr_flags & IFF_RUNNING) != 0;
  if (exists && ::ioctl(probe, SIOCGIFMTU, &request) == 0) mtu_ = request.ifr_mtu;
  if (probe != fd_) ::close(probe);
  if (!exists) {
    set_link(LinkState::kGone);
    return;
  }
  // Deleted and re-created interfaces get a new index: the old binding is dead, re-open.
  const auto index = static_cast<int>(::if_nametoindex(interface_name_.c_str()));
  if (index != interface_index_ || fd_ < 0) {
    if (open_socket()) return;
  }
  set_link(up ? LinkState::kUp : LinkState::kDown);
}

CanEventLoop::CanEventLoop() : epoll_fd_(::epoll_create1(EPOLL_CLOEXEC)) {}

CanEventLoop::~CanEventLoop() {
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
}

std::error_code CanEventLoop::add(SocketCanBus& bus) {
  if (epoll_fd_ < 0) return {EBADF, std::generic_category()};
  epoll_event event{};
  event.events = EPOLLIN;
  event.data.u64 = buses_.size();
  if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, bus.fd(), &event) != 0) return last_error();
  buses_.push_back(&bus);
  return {};
}

std::size_t CanEventLoop::run_once(std::chrono::milliseconds max_wait) {
  return run_once_us(std::chrono::duration_cast<std::chrono::microseconds>(max_wait));
}

std::size_t CanEventLoop::run_once_us(std::chrono::microseconds max_wait) {
  return run_once_us(max_wait, std::chrono::steady_clock::now());
}

std::size_t CanEventLoop::run_once_us(std::chrono::microseconds max_wait,
                                      std::chrono::steady_clock::time_point now) {
  using Clock = std::chrono::steady_clock;
  Clock::time_point deadline = std::min(now + max_wait, next_link_check_);
  for (SocketCanBus* bus : buses_) {
    if (bus->has_pending_tx()) deadline = std::min(deadline, bus->next_retry());
  }
  const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::max(deadline - now, Clock::duration::zero()));
  std::array<epoll_event, 8> events{};
  // epoll_pwait2 (microseconds) where the kernel has it; User-Mode Linux's does not, and an
  // unsupported call must not turn the loop into a spin: fall back to epoll_wait (ms, rounded up).
  int ready = -1;
  if (have_pwait2_) {
    const timespec timeout{static_cast<time_t>(wait.count() / 1000000000),
                           static_cast<long>(wait.count() % 1000000000)};
    ready = ::epoll_pwait2(epoll_fd_, events.data(), static_cast<int>(events.size()), &timeout,
                           nullptr);
    if (ready < 0 && errno != EINTR) have_pwait2_ = false;
  }
  if (!have_pwait2_) {
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(wait);
    ready = ::epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()),
                         static_cast<int>(ms.count()));
  }
  std::size_t received = 0;
  for (int i = 0; i < ready; ++i) {
    received += buses_[events[static_cast<std::size_t>(i)].data.u64]->receive_all();
  }
  for (SocketCanBus* bus : buses_) {
    if (bus->has_pending_tx()) bus->flush();
  }
  if (now >= next_link_check_) {  // the entry time: a link check may come one wait late
    for (SocketCanBus* bus : buses_) {
      const int old_fd = bus->fd();
      bus->check_link();
      if (bus->fd() != old_fd && bus->fd() >= 0) {  // re-opened: register the new socket
        epoll_event event{};
        event.events = EPOLLIN;
        event.data.u64 = static_cast<std::uint64_t>(std::find(buses_.begin(), buses_.end(), bus) -
                                                    buses_.begin());
        ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, bus->fd(), &event);
      }
    }
    next_link_check_ = now + kLinkCheckPeriod;
  }
  return received;
}

void CanEventLoop::run(const std::function<bool()>& until, std::chrono::milliseconds max_wait) {
  while (!until()) run_once(max_wait);
}

}  // namespace plantar::can
