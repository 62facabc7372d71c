// A firmware update of the G474 over FDCAN, through both register models: plantar-flash's client
// talks to the unmodified BootloaderNode (firmware/boot), which runs on the G474 FDCAN driver
// (FD frames with BRS into the RM0440 FDCAN model, its filters from node_filters.hpp) and on the
// G474 slot flash (into the RM0440 flash model: double words, once each). After the boot command
// the reset-time decision must start the new image.
#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <random>
#include <vector>

#include "fdcan_model.hpp"
#include "flash_model.hpp"
#include "model_bus.hpp"
#include "plantar/boot/bootloader.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/flash/flash_client.hpp"
#include "plantar/flash/image_file.hpp"
#include "plantar/hw/stm32g474/board.hpp"
#include "plantar/hw/stm32g474/node_filters.hpp"

namespace {

namespace g4 = plantar::hw::stm32g474;
namespace boot = plantar::boot;
namespace can = plantar::can;
namespace flash = plantar::flash;
using plantar::test::hw::FdcanModel;
using plantar::test::hw::FlashModel;
using plantar::test::hw::WireFrame;

constexpr std::uint8_t kNode = 5;
constexpr std::uint16_t kG474Board = 2;

class FakeClock final : public plantar::hw::Clock {
 public:
  std::uint64_t now_us() const override { return us; }
  std::uint64_t us = 0;
};

WireFrame to_wire(const can::Frame& f) {
  WireFrame w;
  w.id = f.id;
  w.fd = f.fd;
  w.brs = f.bit_rate_switch;
  w.dlc = can::dlc_from_length(f.length);
  w.data.assign(f.data.begin(), f.data.begin() + FdcanModel::bytes_for_dlc(w.dlc, w.fd));
  return w;
}

can::Frame from_wire(const WireFrame& w) {
  can::Frame f;
  f.id = w.id;
  f.fd = w.fd;
  f.bit_rate_switch = w.brs;
  f.length = static_cast<std::uint8_t>(w.data.size());
  std::copy(w.data.begin(), w.data.end(), f.data.begin());
  return f;
}

struct Rig {
  plantar::test::hw::ModelBus bus;
  FdcanModel fdcan;
  FlashModel flash_memory;
  plantar::test::hw::ModelAdapter<FdcanModel> a1{fdcan};
  plantar::test::hw::ModelAdapter<FlashModel> a2{flash_memory};
  g4::Fdcan can_driver;
  g4::AppSlotFlash slot;
  FakeClock clock;
  std::optional<boot::BootloaderNode> node;
  Rig() {
    bus.attach(a1);
    bus.attach(a2);
    const g4::NodeFilters filters = g4::node_filters(kNode);
    g4::FdcanSettings s{};
    filters.apply(s);
    EXPECT_EQ(can_driver.init(s, 100), g4::FdcanInitResult::kOk);
    node.emplace(slot, can_driver, clock, kNode, kG474Board, boot::Version{1, 0, 0});
  }
};

// The bus between the client and the node: frames through the FDCAN model both ways. The
// bootloader polls in a tight loop, far faster than FD frames arrive (a 64-byte frame with BRS is
// ~150 us on the wire), so it polls after every frame; waiting runs it for 1 ms steps. After the
// boot command the node "resets": the decision runs on the slot and, if it starts the image, the
// application's first heartbeat carries the image's version.
class ModelTransport final : public flash::Transport {
 public:
  ModelTransport(Rig& rig, boot::Version app) : rig_(rig), app_(app) {}
  void send(const can::Frame& f) override {
    rig_.fdcan.deliver(to_wire(f));
    ++sent_;
    rig_.clock.us += 150;
    if (!application_started) poll_node();
  }
  std::optional<can::Frame> receive(std::chrono::microseconds timeout) override {
    for (long waited = 0;; waited += 1000) {
      if (!pending_.empty()) {
        const can::Frame f = pending_.front();
        pending_.erase(pending_.begin());
        return f;
      }
      if (waited >= timeout.count()) return std::nullopt;
      step();
    }
  }
  std::chrono::steady_clock::time_point now() override {
    return std::chrono::steady_clock::time_point{std::chrono::microseconds{rig_.clock.us}};
  }
  bool application_started = false;
  int sent_ = 0;

 private:
  void step() {
    rig_.clock.us += 1000;
    if (!application_started) {
      poll_node();
    } else if (rig_.clock.us % 100000u < 1000u) {
      can::Heartbeat hb{};
      hb.alive_counter = counter_.next();
      hb.node_state = can::NodeState::kOperational;
      hb.node_type = can::NodeType::kMotorDriver;
      hb.fw_major = app_.major;
      hb.fw_minor = app_.minor;
      hb.fw_patch = app_.patch;
      can::Frame f{};
      EXPECT_TRUE(can::encode(hb, f, kNode).ok());
      pending_.push_back(f);
    }
  }
  void poll_node() {
    rig_.node->poll();
    for (const WireFrame& w : rig_.fdcan.transmit()) pending_.push_back(from_wire(w));
    if (rig_.node->leave_requested()) {
      application_started = boot::decide(rig_.slot, kG474Board, false).run_application();
    }
  }
  Rig& rig_;
  boot::Version app_;
  std::vector<can::Frame> pending_;
  can::E2eCounter counter_;
};

std::vector<std::uint8_t> payload(std::size_t n) {
  std::mt19937 rng(28);
  std::vector<std::uint8_t> p(n);
  for (auto& b : p) b = static_cast<std::uint8_t>(rng());
  return p;
}

TEST(G474Update, FlashesAnImageOverFdcanIntoTheSlotAndBootsIt) {
  Rig rig;
  const boot::Version v{2, 1, 0};
  const flash::ImageFile image =
      flash::parse_image(flash::make_image(payload(5000), kG474Board, v));
  ModelTransport transport(rig, v);
  flash::FlashOptions o;
  o.node_id = kNode;
  o.fd = true;
  flash::FlashClient client(transport, o);
  const flash::FlashReport report = client.flash(image);
  EXPECT_TRUE(report.before.in_bootloader);
  EXPECT_EQ(report.before.board_id, kG474Board);
  EXPECT_EQ(report.before.slot_bytes, g4::AppSlotFlash::kSize);
  EXPECT_TRUE(transport.application_started) << "the decision starts the committed image";
  EXPECT_EQ(report.after, v);
  EXPECT_EQ(rig.flash_memory.sr() & 0xFAu, 0u) << "no programming error in the flash model";
  // The slot holds the image byte for byte, committed at offset 64.
  std::vector<std::uint8_t> back(image.bytes.size());
  ASSERT_TRUE(rig.slot.read_bytes(0, back.data(), back.size()));
  for (std::size_t k = 0; k < back.size(); ++k) {
    if (k >= boot::kCommitOffset && k < boot::kCommitOffset + 4u) {
      EXPECT_EQ(back[k], 0u) << k;
    } else {
      ASSERT_EQ(back[k], image.bytes[k]) << k;
    }
  }
  EXPECT_EQ(rig.can_driver.counters().rx_overruns, 0u);
}

TEST(G474Update, RefusesAnF405ImageBeforeErasing) {
  Rig rig;
  const boot::Version v{2, 1, 0};
  const flash::ImageFile image = flash::parse_image(flash::make_image(payload(3000), 1, v));
  ModelTransport transport(rig, v);
  flash::FlashOptions o;
  o.node_id = kNode;
  flash::FlashClient client(transport, o);
  EXPECT_THROW(client.flash(image), flash::FlashRefused);
  EXPECT_EQ(rig.flash_memory.erases(), 0u);
}

}  // namespace
