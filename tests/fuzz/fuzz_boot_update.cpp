// libFuzzer: the bootloader's update server (firmware/boot update_server.hpp) and the image
// header parsers (firmware/boot image.hpp, host/flash image_file.hpp) under arbitrary input.
// Mode 0: the input as an image file (parse_image, parse_header): a header parse_header calls
// valid describes a payload that fits the slot, and parse_image accepts only images whose size
// and payload CRC match. Mode 1: a script of CAN frames to the server - raw frames (any id,
// length, bytes), well-formed commands with arbitrary arguments, and complete uploads of an
// image made from input bytes with lost, repeated or corrupted frames. After every frame: the
// server asks to boot only an image check_image calls valid and committed, every response it
// sends encodes, and its counters only grow.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "plantar/boot/image.hpp"
#include "plantar/boot/update_server.hpp"
#include "plantar/flash/image_file.hpp"
#include "plantar/hw/sim/sim_flash.hpp"
#include "plantar/node/can_port.hpp"
#include "plantar/node/crc32.hpp"

namespace {

namespace can = plantar::can;
namespace boot = plantar::boot;
namespace hw = plantar::hw;

constexpr std::uint8_t kNode = 5;
constexpr std::uint16_t kBoard = 0x0107;
constexpr std::size_t kSlotBytes = 8 * 1024;
constexpr std::size_t kSectorBytes = 2 * 1024;

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  std::size_t left() const { return at_ < size_ ? size_ - at_ : 0; }
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// The node's controller: hands the server nothing, checks every response it sends.
class ResponseChecker : public hw::CanController {
 public:
  bool send(const hw::CanFrame& frame) override {
    can::BootResponse r{};
    if (!can::decode(plantar::node::to_protocol(frame), r).ok()) std::abort();
    ++responses;
    last = r;
    return true;
  }
  bool receive(hw::CanFrame&) override { return false; }
  hw::CanErrorState error_state() const override { return {}; }
  bool supports_fd() const override { return true; }
  std::uint32_t responses = 0;
  can::BootResponse last{};
};

struct Rig {
  hw::sim::SimFlashStorage flash{kSlotBytes, kSectorBytes};
  ResponseChecker controller;
  plantar::node::CanPort port{controller, kNode};
  boot::UpdateServer server{flash, port, kBoard, boot::Version{1, 0, 0}};

  template <typename Message>
  void deliver(const Message& m) {
    can::Frame f{};
    if (!can::encode(m, f, kNode).ok()) std::abort();  // the harness built a bad message
    server.on_frame(f);
  }
  void command(can::BootOp op, std::uint16_t arg16, std::uint32_t arg32) {
    can::BootCommand c{};
    c.boot_op = op;
    c.arg16 = arg16;
    c.arg32 = arg32;
    deliver(c);
  }
};

std::uint64_t le(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{p[i]} << (8 * i);
  return v;
}

// A whole update of an image built from input bytes; `faults` perturbs it.
void upload(Rig& rig, Input& in) {
  // Up to a little more than the slot holds, but no more than the input has left (so the cost
  // of an execution follows its length).
  const std::size_t most = std::min(kSlotBytes - boot::kHeaderRegionBytes + 64, in.left() + 1);
  const std::size_t payload_size = 1 + in.u16() % most;
  std::vector<std::uint8_t> payload(payload_size);
  for (auto& b : payload) b = in.byte();
  const std::uint8_t faults = in.byte();
  std::vector<std::uint8_t> image = plantar::flash::make_image(payload, kBoard, {1, 2, 3});
  if ((faults & 0x01) != 0) image[in.u16() % image.size()] ^= in.byte() | 1u;  // corrupt a byte
  const bool classic = (faults & 0x02) != 0;
  rig.command(can::BootOp::kBegin, kBoard, static_cast<std::uint32_t>(image.size()));
  rig.command(can::BootOp::kErase, 0, 0);
  const std::size_t frame_bytes = classic ? boot::kClassicFrameBytes : boot::kFdFrameBytes;
  const std::uint8_t drop = in.byte();
  for (std::size_t block = 0; block * boot::kBlockBytes < image.size(); ++block) {
    const std::size_t start = block * boot::kBlockBytes;
    const std::size_t length = std::min(boot::kBlockBytes, image.size() - start);
    std::uint8_t chunk[boot::kFdFrameBytes];
    for (std::size_t f = 0; f * frame_bytes < length; ++f) {
      if ((faults & 0x04) != 0 && (f + block) % 256 == drop) continue;  // a lost frame
      std::memset(chunk, 0xFF, sizeof chunk);
      std::memcpy(chunk, image.data() + start + f * frame_bytes,
                  std::min(frame_bytes, length - f * frame_bytes));
      if (classic) {
        can::BootDataClassic d{};
        d.block_lsb = static_cast<std::uint8_t>(block);
        d.frame = static_cast<std::uint8_t>(f);
        d.data = le(chunk, boot::kClassicFrameBytes);
        rig.deliver(d);
      } else {
        can::BootData d{};
        d.block = static_cast<std::uint16_t>(block);
        d.frame = static_cast<std::uint8_t>(f);
        std::uint64_t* words[7] = {&d.data0, &d.data1, &d.data2, &d.data3,
                                   &d.data4, &d.data5, &d.data6};
        for (std::size_t w = 0; w < 7; ++w) *words[w] = le(chunk + 8 * w, 8);
        d.data7 = static_cast<std::uint32_t>(le(chunk + 56, 4));
        rig.deliver(d);
      }
    }
    const std::uint32_t crc = plantar::node::crc32(image.data() + start, length);
    rig.command(can::BootOp::kBlock, static_cast<std::uint16_t>(block),
                (faults & 0x08) != 0 && block == drop % 8 ? crc ^ 1u : crc);
    if ((faults & 0x10) != 0) {
      rig.command(can::BootOp::kBlock, static_cast<std::uint16_t>(block), crc);  // a repeat
    }
  }
  rig.command(can::BootOp::kVerify, 0, plantar::node::crc32(image.data(), image.size()));
  if ((faults & 0x20) == 0) rig.command(can::BootOp::kCommit, 0, 0);
}

void check(Rig& rig, const boot::UpdateCounters& before) {
  if (rig.server.boot_requested() &&
      boot::check_image(rig.flash, kBoard, true).status != boot::ImageStatus::kValid) {
    std::abort();
  }
  const boot::UpdateCounters& c = rig.server.counters();
  if (c.data_frames < before.data_frames || c.stray_frames < before.stray_frames ||
      c.blocks_written < before.blocks_written || c.block_retries < before.block_retries) {
    std::abort();
  }
  // One step (an upload, a command or a frame) writes at most the blocks a slot holds, plus the
  // blocks it wrote again. (The bound was on the script's total, which grows with its uploads:
  // finding 6, docs/fuzzing.md.)
  const std::uint32_t written = c.blocks_written - before.blocks_written;
  const std::uint32_t retried = c.block_retries - before.block_retries;
  if (written > kSlotBytes / boot::kBlockBytes + retried) std::abort();
}

void script(const std::uint8_t* data, std::size_t size) {
  Rig rig;
  Input in(data, size);
  while (!in.empty()) {
    const boot::UpdateCounters before = rig.server.counters();
    const std::uint32_t responses = rig.controller.responses;
    const std::uint8_t op = in.byte() % 4;
    if (op == 0) {  // a raw frame, mostly with one of the boot ids
      can::Frame f{};
      const std::uint32_t bases[4] = {can::BootCommand::kInfo.base_id, can::BootData::kInfo.base_id,
                                      can::BootDataClassic::kInfo.base_id, 0};
      const std::uint8_t pick = in.byte();
      f.id = (pick % 4 == 3 ? in.u16() & 0x7FFu : bases[pick % 4] | kNode);
      f.fd = (pick & 0x10) != 0;
      f.length = static_cast<std::uint8_t>(in.byte() % (can::kFdMaxLength + 1));
      for (std::size_t i = 0; i < f.length; ++i) f.data[i] = in.byte();
      rig.server.on_frame(f);
    } else if (op == 1) {
      const auto boot_op = static_cast<can::BootOp>(in.byte() % 8);
      const std::uint16_t arg16 = in.u16();
      rig.command(boot_op, arg16, in.u32());
      if (rig.controller.responses != responses + 1) std::abort();  // every command answered
    } else if (op == 2) {
      upload(rig, in);
    } else {
      rig.command(can::BootOp::kBoot, 0, 0);
      if (rig.controller.last.boot_result == can::BootResult::kOk && !rig.server.boot_requested()) {
        std::abort();
      }
    }
    check(rig, before);
  }
}

void image_file(const std::uint8_t* data, std::size_t size) {
  boot::ImageHeader header{};
  if (size >= boot::kHeaderBytes &&
      boot::parse_header(data, kSlotBytes, kBoard, header) == boot::ImageStatus::kValid &&
      std::size_t{header.payload_size} + boot::kHeaderRegionBytes > kSlotBytes) {
    std::abort();
  }
  try {
    const plantar::flash::ImageFile image =
        plantar::flash::parse_image(std::vector<std::uint8_t>(data, data + size));
    if (image.bytes.size() != image.header.payload_size + boot::kHeaderRegionBytes ||
        plantar::node::crc32(image.bytes.data() + boot::kHeaderRegionBytes,
                             image.header.payload_size) != image.header.payload_crc) {
      std::abort();
    }
  } catch (const plantar::flash::ImageFileError& e) {
    if (e.what()[0] == '\0') std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] % 2 == 0) {
    image_file(data + 1, size - 1);
  } else {
    script(data + 1, size - 1);
  }
  return 0;
}
