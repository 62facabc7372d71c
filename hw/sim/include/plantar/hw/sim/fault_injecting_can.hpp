// Fault injection on a node's CAN link (issue 12): a CanController decorator between a node and
// its controller (a SimCanEndpoint in process, a SocketCanController on vcan) that, with a seeded
// random draw per frame, loses it, corrupts it, duplicates it or holds it back - both the frames
// the node sends (the bus then carries the faulty stream) and those it receives (the node then
// sees a faulty stream while the bus, and every other listener, carries the frames intact) - and
// that can put the node bus-off. The same class serves the in-process tests and
// plantar-sim-motor (--fault-* options), so both inject exactly the same faults.
//
// What each fault models:
//  - loss: the frame never reaches the wire, or never reaches the node.
//  - corruption: one bit flipped in a frame the `corruptible` predicate selects. A bit error on
//    the wire itself is caught by the CAN CRC-15 and the frame retransmitted; what gets through
//    is corruption beyond the link layer (controller, gateway, memory), which the E2E CRC-8 of
//    the protected messages exists to catch: tests select the E2E-protected messages.
//  - duplication: the frame twice (a retransmission after a lost acknowledgement).
//  - delay: the frame delay_us late, behind newer frames (reordering).
//  - bus-off: until bus_off_until(t) the node neither sends nor receives; at t its controller has
//    recovered (128 x 11 recessive bits) and both work again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <stdexcept>
#include <utility>

#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/motor_io.hpp"  // hw::Clock

namespace plantar::hw::sim {

struct CanFaultSpec {
  double loss = 0;       // probability a transmitted frame is lost
  double corrupt = 0;    // probability a corruptible frame gets one bit flipped
  double duplicate = 0;  // probability a frame is sent twice
  double delay = 0;      // probability a frame is held back by delay_us
  std::uint32_t delay_us = 0;
  std::uint64_t seed = 1;

  // Throws std::invalid_argument when a probability is outside [0, 1] (or NaN).
  void validate() const {
    for (const double p : {loss, corrupt, duplicate, delay}) {
      if (!(p >= 0.0 && p <= 1.0)) {
        throw std::invalid_argument("CAN fault probabilities must be within [0, 1]");
      }
    }
  }
  bool any() const { return loss > 0 || corrupt > 0 || duplicate > 0 || delay > 0; }
};

struct CanFaultCounters {
  std::uint64_t frames = 0;  // frames that passed the fault layer in this direction
  std::uint64_t lost = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t delayed = 0;
  std::uint64_t bus_off = 0;  // refused (transmit) or dropped (receive) while bus-off
};

class FaultInjectingCan final : public CanController {
 public:
  using Corruptible = std::function<bool(const CanFrame&)>;

  // `inner` and `clock` outlive this object. `corruptible` selects the frames corruption may
  // hit (empty: every frame with a payload).
  FaultInjectingCan(CanController& inner, const Clock& clock, const CanFaultSpec& spec,
                    Corruptible corruptible = {})
      : inner_(inner),
        clock_(clock),
        spec_(spec),
        corruptible_(std::move(corruptible)),
        rng_(spec.seed) {
    spec_.validate();
  }

  bool send(const CanFrame& frame) override {
    release_due();
    if (bus_off_now()) {
      ++tx_.bus_off;
      return false;
    }
    CanFrame out = frame;
    switch (fate(out, tx_)) {
      case Fate::kLost:
        return true;  // handed over; lost on the way
      case Fate::kDelayed:
        tx_held_.push_back({clock_.now_us() + spec_.delay_us, out});
        return true;
      case Fate::kTwice:
        if (!inner_.send(out)) return false;
        inner_.send(out);
        return true;
      case Fate::kOnce:
        break;
    }
    return inner_.send(out);
  }

  bool receive(CanFrame& frame) override {
    release_due();
    CanFrame in{};
    while (inner_.receive(in)) {
      if (bus_off_now()) {
        ++rx_.bus_off;  // not on the bus: deaf
        continue;
      }
      switch (fate(in, rx_)) {
        case Fate::kLost:
          break;
        case Fate::kDelayed:
          rx_held_.push_back({clock_.now_us() + spec_.delay_us, in});
          break;
        case Fate::kTwice:
          rx_ready_.push_back(in);
          rx_ready_.push_back(in);
          break;
        case Fate::kOnce:
          rx_ready_.push_back(in);
          break;
      }
    }
    if (rx_ready_.empty()) return false;
    frame = rx_ready_.front();
    rx_ready_.pop_front();
    return true;
  }

  CanErrorState error_state() const override {
    CanErrorState s = inner_.error_state();
    if (bus_off_now()) {
      s.bus_off = true;
      s.tx_error_count = 255;
    }
    return s;
  }
  bool supports_fd() const override { return inner_.supports_fd(); }

  // Bus-off from now until `until_us` (the clock's time); what it had queued is lost.
  void bus_off_until(std::uint64_t until_us) {
    bus_off_until_us_ = until_us;
    tx_held_.clear();
    rx_held_.clear();
    rx_ready_.clear();
  }
  bool bus_off_now() const { return clock_.now_us() < bus_off_until_us_; }
  // Sends the held frames that are due and queues the held received ones; send and receive
  // call it, and a node loop that may do neither for a while should.
  void release_due() {
    const std::uint64_t now = clock_.now_us();
    while (!tx_held_.empty() && tx_held_.front().release_us <= now) {
      inner_.send(tx_held_.front().frame);
      tx_held_.pop_front();
    }
    while (!rx_held_.empty() && rx_held_.front().release_us <= now) {
      rx_ready_.push_back(rx_held_.front().frame);
      rx_held_.pop_front();
    }
  }
  const CanFaultCounters& tx_counters() const { return tx_; }
  const CanFaultCounters& rx_counters() const { return rx_; }
  const CanFaultSpec& spec() const { return spec_; }

 private:
  enum class Fate { kOnce, kLost, kTwice, kDelayed };
  struct Held {
    std::uint64_t release_us;
    CanFrame frame;
  };

  // Draws what happens to one frame (and corrupts it in place when that is drawn).
  Fate fate(CanFrame& f, CanFaultCounters& counters) {
    ++counters.frames;
    if (draw(spec_.loss)) {
      ++counters.lost;
      return Fate::kLost;
    }
    if (f.length > 0 && (!corruptible_ || corruptible_(f)) && draw(spec_.corrupt)) {
      const auto bit = static_cast<unsigned>(next() % (8u * f.length));
      f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
      ++counters.corrupted;
    }
    if (draw(spec_.delay)) {
      ++counters.delayed;
      return Fate::kDelayed;
    }
    if (draw(spec_.duplicate)) {
      ++counters.duplicated;
      return Fate::kTwice;
    }
    return Fate::kOnce;
  }

  std::uint64_t next() {  // splitmix64: the same sequence per seed on every platform
    std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  bool draw(double p) { return p > 0 && static_cast<double>(next() >> 11) * 0x1.0p-53 < p; }

  CanController& inner_;
  const Clock& clock_;
  CanFaultSpec spec_;
  Corruptible corruptible_;
  std::uint64_t rng_;
  std::deque<Held> tx_held_, rx_held_;  // in release order: one delay for all
  std::deque<CanFrame> rx_ready_;
  std::uint64_t bus_off_until_us_ = 0;
  CanFaultCounters tx_{}, rx_{};
};

}  // namespace plantar::hw::sim
