// The bootloader's side of the firmware update protocol over CAN (can_defs/README.md,
// "Firmware update"): begin (board id, size; checked before anything is erased), erase, blocks
// of 1024 bytes sent as BootData (CAN FD, 60 bytes a frame) or BootDataClassic (6 bytes a
// frame) and closed by a block command with the block's CRC-32, verify (CRC-32 of the whole
// image, header checks), commit (programs the commit word), boot. Every command is answered
// with a BootResponse carrying the block expected next, so a host that lost frames or answers
// resumes from there; a block command for a block already written is answered again, not
// rewritten. Heap-free; the block buffer is the only large member (1 KiB).
#pragma once

#include <cstddef>
#include <cstdint>

#include "plantar/boot/image.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/hw/image_flash.hpp"
#include "plantar/node/can_port.hpp"

namespace plantar::boot {

inline constexpr std::size_t kBlockBytes = 1024;
inline constexpr std::size_t kFdFrameBytes = 60;
inline constexpr std::size_t kClassicFrameBytes = 6;
inline constexpr std::size_t kMaxFramesPerBlock =
    (kBlockBytes + kClassicFrameBytes - 1) / kClassicFrameBytes;  // 171

// What BootCommand query (arg16) returns in BootResponse.value.
enum class QuerySelector : std::uint16_t {
  kSlotSize = 0,  // largest image file (header region + payload), bytes
  kBoardId = 1,
  kBootloaderVersion = 2,  // Version::packed()
  kImageVersion = 3,       // of the valid image in the slot, 0xFFFFFFFF if none
  kImageStatus = 4,        // ImageStatus of the slot
};

struct UpdateCounters {
  std::uint32_t data_frames = 0;
  std::uint32_t stray_frames = 0;  // data for another block than the one expected
  std::uint32_t blocks_written = 0;
  std::uint32_t block_retries = 0;  // incomplete or CRC-failed blocks the host had to resend
};

class UpdateServer {
 public:
  UpdateServer(hw::ImageFlash& flash, node::CanPort& port, std::uint16_t board_id,
               Version bootloader_version);

  // Takes BootCommand / BootData / BootDataClassic frames addressed to this node.
  void on_frame(const can::Frame& frame);
  can::BootState state() const { return state_; }
  // A boot command found a valid committed image, and no command other than a query came since.
  bool boot_requested() const { return boot_requested_; }
  const UpdateCounters& counters() const { return counters_; }

 private:
  void on_command(const can::BootCommand& c);
  void on_data(std::uint16_t block, std::uint8_t frame, const std::uint8_t* bytes,
               std::size_t frame_bytes);
  can::BootResult begin(std::uint16_t board_id, std::uint32_t size);
  can::BootResult close_block(std::uint16_t block, std::uint32_t crc, std::uint32_t& value);
  can::BootResult verify(std::uint32_t crc, std::uint32_t& value);
  can::BootResult commit();
  std::uint32_t query(std::uint16_t selector);
  std::size_t block_length(std::uint16_t block) const;
  void reset_block();
  void respond(can::BootOp op, can::BootResult result, std::uint32_t value);

  hw::ImageFlash* flash_;
  node::CanPort* port_;
  std::uint16_t board_id_;
  Version version_;
  can::BootState state_{can::BootState::kIdle};
  std::uint32_t image_size_{0};
  std::uint16_t next_block_{0};
  std::size_t frame_bytes_{kFdFrameBytes};  // of the block being received
  std::uint8_t buffer_[kBlockBytes];
  std::uint32_t received_[(kMaxFramesPerBlock + 31) / 32];
  bool boot_requested_{false};
  UpdateCounters counters_{};
};

}  // namespace plantar::boot
