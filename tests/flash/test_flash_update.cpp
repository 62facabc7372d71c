// Firmware update over CAN, in process: the flash client against the simulated motor driver
// (its bootloader and application firmware) on the sim bus, with lost frames, lost answers,
// power loss mid-update and the refusals that must happen before anything is erased.
#include <gtest/gtest.h>

#include <random>

#include "plantar/boot/board_layout.hpp"
#include "plantar/boot/update_server.hpp"
#include "plantar/flash/flash_client.hpp"
#include "plantar/hw/sim/sim_can_bus.hpp"
#include "plantar/node/can_port.hpp"
#include "plantar/simnode/motor_node_runtime.hpp"

namespace {

namespace boot = plantar::boot;
namespace flash = plantar::flash;
using plantar::hw::sim::SimCanBus;
using plantar::hw::sim::SimFlashStorage;
using Mode = plantar::simnode::MotorNodeRuntime::Mode;

std::vector<std::uint8_t> payload(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> p(n);
  for (auto& b : p) b = static_cast<std::uint8_t>(rng());
  return p;
}

flash::ImageFile image(boot::Version v, std::size_t bytes = 20000, std::uint16_t board = 1) {
  return flash::parse_image(flash::make_image(payload(bytes, v.packed()), board, v));
}

// The host end of the sim bus; waiting for a frame runs the simulated node.
class SimTransport final : public flash::Transport {
 public:
  SimTransport(plantar::hw::sim::SimCanEndpoint& endpoint, plantar::simnode::MotorNodeRuntime& node)
      : endpoint_(endpoint), node_(node) {}
  void send(const plantar::can::Frame& f) override {
    if (!endpoint_.send(plantar::node::to_link(f))) throw flash::FlashError("sim bus refused");
  }
  std::optional<plantar::can::Frame> receive(std::chrono::microseconds timeout) override {
    for (long waited_us = 0;; waited_us += 1000) {
      plantar::hw::CanFrame raw{};
      if (endpoint_.receive(raw)) return plantar::node::to_protocol(raw);
      if (waited_us >= timeout.count()) return std::nullopt;
      if (node_.mode() != Mode::kPoweredOff) node_.step_1ms();
      time_ += std::chrono::milliseconds{1};
    }
  }
  // Simulated time: timeouts mean the same as on a real bus, whatever the host's speed.
  std::chrono::steady_clock::time_point now() override { return time_; }

 private:
  plantar::hw::sim::SimCanEndpoint& endpoint_;
  plantar::simnode::MotorNodeRuntime& node_;
  std::chrono::steady_clock::time_point time_{};
};

struct Rig {
  explicit Rig(plantar::simnode::MotorNodeOptions options = {})
      : slot(boot::kSlotBytes, 16 * 1024),
        params(16 * 1024),
        node_can(bus.attach(4096)),
        host_can(bus.attach(1 << 16)),
        node(node_can, slot, params, options),
        transport(host_can, node) {}

  void provision(const flash::ImageFile& img) {
    slot.erase_range(0, img.bytes.size());
    slot.program(0, img.bytes.data(), img.bytes.size());
    const std::uint8_t zero[4] = {};
    slot.program(boot::kCommitOffset, zero, 4);
  }
  flash::FlashClient client(flash::FlashOptions o = {}) {
    o.node_id = 1;
    return flash::FlashClient(transport, o);
  }

  SimCanBus bus;
  SimFlashStorage slot;
  SimFlashStorage params;
  plantar::hw::sim::SimCanEndpoint& node_can;
  plantar::hw::sim::SimCanEndpoint& host_can;
  plantar::simnode::MotorNodeRuntime node;
  SimTransport transport;
};

}  // namespace

TEST(ImageFile, RoundTripAndCorruptionDetected) {
  const auto bytes = flash::make_image(payload(3000, 7), 1, {2, 3, 4});
  const auto img = flash::parse_image(bytes);
  EXPECT_EQ(img.header.version, (boot::Version{2, 3, 4}));
  EXPECT_EQ(img.header.payload_size, 3000u);
  auto corrupted = bytes;
  corrupted[1000] ^= 0x40;
  EXPECT_THROW(flash::parse_image(corrupted), flash::ImageFileError);
  auto truncated = bytes;
  truncated.pop_back();
  EXPECT_THROW(flash::parse_image(truncated), flash::ImageFileError);
  auto bad_header = bytes;
  bad_header[9] = 99;  // version byte: header CRC no longer matches
  EXPECT_THROW(flash::parse_image(bad_header), flash::ImageFileError);
  EXPECT_THROW(flash::parse_version("1.2"), flash::ImageFileError);
  EXPECT_THROW(flash::parse_version("1.2.300"), flash::ImageFileError);
}

TEST(BootDecision, RunsOnlyAValidCommittedImageForThisBoard) {
  Rig rig;
  EXPECT_EQ(boot::decide(rig.slot, 1, false).image.status, boot::ImageStatus::kNoImage);
  const auto img = image({1, 0, 0});
  rig.slot.program(0, img.bytes.data(), img.bytes.size());
  EXPECT_EQ(boot::decide(rig.slot, 1, false).image.status, boot::ImageStatus::kNotCommitted);
  const std::uint8_t zero[4] = {};
  rig.slot.program(boot::kCommitOffset, zero, 4);
  EXPECT_TRUE(boot::decide(rig.slot, 1, false).run_application());
  EXPECT_EQ(boot::decide(rig.slot, 1, true).reason, boot::BootReason::kStayRequested);
  EXPECT_EQ(boot::decide(rig.slot, 2, false).image.status, boot::ImageStatus::kWrongBoard);
  rig.slot.bytes()[boot::kHeaderRegionBytes + 10] ^= 0x01;  // one bit of the payload
  EXPECT_EQ(boot::decide(rig.slot, 1, false).image.status, boot::ImageStatus::kBadPayload);
}

TEST(FlashUpdate, EmptyBoardGetsItsFirstImage) {
  Rig rig;
  rig.node.reset();
  ASSERT_EQ(rig.node.mode(), Mode::kBootloader);
  auto client = rig.client();
  const auto report = client.flash(image({1, 2, 0}));
  EXPECT_TRUE(report.before.in_bootloader);
  EXPECT_EQ(report.after, (boot::Version{1, 2, 0}));
  EXPECT_EQ(rig.node.mode(), Mode::kApplication);
  EXPECT_EQ(report.block_retries, 0);
}

TEST(FlashUpdate, RunningApplicationHandsOverAndComesBackWithTheNewVersion) {
  Rig rig;
  rig.provision(image({1, 0, 0}));
  rig.node.reset();
  ASSERT_EQ(rig.node.mode(), Mode::kApplication);
  auto client = rig.client();
  const auto before = client.probe();
  EXPECT_FALSE(before.in_bootloader);
  EXPECT_EQ(before.version, (boot::Version{1, 0, 0}));
  EXPECT_EQ(before.board_id, boot::kMotorDriverBoardId);
  EXPECT_EQ(before.slot_bytes, boot::kSlotBytes);
  const auto report = client.flash(image({1, 1, 0}));
  EXPECT_EQ(report.after, (boot::Version{1, 1, 0}));
  EXPECT_EQ(rig.node.mode(), Mode::kApplication);
  EXPECT_GE(rig.node.resets(), 3);  // app -> bootloader -> app
}

TEST(FlashUpdate, LostDataFramesAndLostAnswersAreRecovered) {
  Rig rig;
  rig.node.reset();
  std::mt19937 rng(3);
  int dropped_data = 0, dropped_answers = 0;
  rig.bus.set_fault_hook([&](plantar::hw::CanFrame& f) {
    const std::uint32_t base = f.id & ~0x3Fu;
    std::uniform_real_distribution<double> u(0, 1);
    if (base == plantar::can::BootData::kInfo.base_id && u(rng) < 0.05) {
      ++dropped_data;
      return SimCanBus::Fate::kDrop;
    }
    if (base == plantar::can::BootResponse::kInfo.base_id && u(rng) < 0.10) {
      ++dropped_answers;
      return SimCanBus::Fate::kDrop;
    }
    return SimCanBus::Fate::kDeliver;
  });
  auto client = rig.client();
  const auto report = client.flash(image({1, 3, 0}, 60000));
  EXPECT_EQ(report.after, (boot::Version{1, 3, 0}));
  EXPECT_GT(dropped_data, 0);
  EXPECT_GT(dropped_answers, 0);
  EXPECT_GT(report.block_retries, 0);
  EXPECT_GT(report.command_retries, 0);
  // What the slot holds is byte for byte the image (committed).
  const auto expected = image({1, 3, 0}, 60000);
  for (std::size_t i = 0; i < expected.bytes.size(); ++i) {
    if (i >= boot::kCommitOffset && i < boot::kCommitOffset + 4) continue;
    ASSERT_EQ(rig.slot.bytes()[i], expected.bytes[i]) << "byte " << i;
  }
}

TEST(FlashUpdate, CorruptionOnTheWireIsCaughtByTheBlockCrc) {
  Rig rig;
  rig.node.reset();
  int corrupted = 0;
  rig.bus.set_fault_hook([&](plantar::hw::CanFrame& f) {
    if ((f.id & ~0x3Fu) == plantar::can::BootData::kInfo.base_id && ++corrupted % 37 == 0) {
      f.data[20] ^= 0x08;  // a bit flip CAN's own CRC would have caught: here it gets through
    }
    return SimCanBus::Fate::kDeliver;
  });
  auto client = rig.client();
  const auto report = client.flash(image({1, 4, 0}, 40000));
  EXPECT_EQ(report.after, (boot::Version{1, 4, 0}));
  EXPECT_GT(report.block_retries, 0);
}

TEST(FlashUpdate, PowerLossMidUpdateLeavesTheBootloaderAndAReflashSucceeds) {
  plantar::simnode::MotorNodeOptions options;
  options.power_loss_after_blocks = 10;
  Rig rig(options);
  rig.provision(image({1, 0, 0}));
  rig.node.reset();
  flash::FlashOptions quick;
  quick.max_retries = 2;
  auto client = rig.client(quick);
  EXPECT_THROW(client.flash(image({1, 1, 0})), flash::FlashError);
  ASSERT_EQ(rig.node.mode(), Mode::kPoweredOff);
  rig.node.reset();  // power back
  EXPECT_EQ(rig.node.mode(), Mode::kBootloader);
  EXPECT_NE(rig.node.last_decision().image.status, boot::ImageStatus::kValid);
  auto again = rig.client();
  const auto report = again.flash(image({1, 1, 0}));
  EXPECT_TRUE(report.before.in_bootloader);
  EXPECT_FALSE(report.before.slot_version.has_value());
  EXPECT_EQ(report.after, (boot::Version{1, 1, 0}));
}

TEST(FlashUpdate, RefusalsHappenBeforeAnythingIsErased) {
  Rig rig;
  rig.provision(image({2, 0, 0}));
  rig.node.reset();
  const std::size_t erases = rig.slot.erase_count();
  auto client = rig.client();
  const auto expect_refused = [&](const flash::ImageFile& img, const std::string& reason) {
    try {
      client.flash(img);
      ADD_FAILURE() << "not refused: " << reason;
    } catch (const flash::FlashRefused& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
    EXPECT_EQ(rig.slot.erase_count(), erases);
    EXPECT_EQ(rig.node.mode(), Mode::kApplication);
  };
  expect_refused(image({2, 1, 0}, 20000, 7), "board 7");
  expect_refused(image({1, 9, 0}), "downgrade");
  expect_refused(image({2, 1, 0}, boot::kSlotBytes), "larger than the application slot");
  flash::FlashOptions force;
  force.force = true;
  auto forced = rig.client(force);
  EXPECT_EQ(forced.flash(image({1, 9, 0})).after, (boot::Version{1, 9, 0}));
}

// Fuzzing finding (tests/fuzz/fuzz_boot_update.cpp): a boot request outlived a following erase
// (both in one bootloader poll), so the server asked to boot a slot that no longer held an image.
TEST(UpdateServer, ABootRequestIsWithdrawnByALaterCommandThatMayChangeTheSlot) {
  SimCanBus bus;
  auto& node_end = bus.attach(64);
  auto& host_end = bus.attach(64);
  SimFlashStorage slot(64 * 1024, 16 * 1024);
  const flash::ImageFile img = image({1, 0, 0}, 3000);
  slot.program(0, img.bytes.data(), img.bytes.size());
  const std::uint8_t zero[4] = {};
  slot.program(boot::kCommitOffset, zero, 4);
  plantar::node::CanPort port(node_end, 1);
  boot::UpdateServer server(slot, port, 1, boot::Version{1, 0, 0});
  const auto command = [&](plantar::can::BootOp op, std::uint16_t arg16, std::uint32_t arg32) {
    plantar::can::BootCommand c{};
    c.boot_op = op;
    c.arg16 = arg16;
    c.arg32 = arg32;
    plantar::can::Frame f{};
    ASSERT_TRUE(plantar::can::encode(c, f, 1).ok());
    server.on_frame(f);
  };
  command(plantar::can::BootOp::kBoot, 0, 0);
  EXPECT_TRUE(server.boot_requested());
  command(plantar::can::BootOp::kQuery, 0, 0);  // a query changes nothing
  EXPECT_TRUE(server.boot_requested());
  command(plantar::can::BootOp::kBegin, 1, 4096);
  command(plantar::can::BootOp::kErase, 0, 0);
  EXPECT_FALSE(server.boot_requested());
  EXPECT_NE(boot::check_image(slot, 1, true).status, boot::ImageStatus::kValid);
  command(plantar::can::BootOp::kBoot, 0, 0);  // nothing valid to boot now
  EXPECT_FALSE(server.boot_requested());
  plantar::hw::CanFrame answer{};
  int answers = 0;
  while (host_end.receive(answer)) ++answers;
  EXPECT_EQ(answers, 5);  // every command answered
}

TEST(FlashUpdate, ClassicFramesWorkToo) {
  Rig rig;
  rig.node.reset();
  flash::FlashOptions classic;
  classic.fd = false;
  auto client = rig.client(classic);
  const auto report = client.flash(image({1, 5, 0}, 5000));
  EXPECT_EQ(report.after, (boot::Version{1, 5, 0}));
  EXPECT_EQ(report.data_frames, (5512 + 1023) / 1024 * 171 - (171 - (5512 % 1024 + 5) / 6));
}
