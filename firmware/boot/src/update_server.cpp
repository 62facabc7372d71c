#include "plantar/boot/update_server.hpp"

#include "plantar/node/crc32.hpp"

namespace plantar::boot {
namespace {

using can::BootOp;
using can::BootResult;
using can::BootState;

std::size_t frames_for(std::size_t length, std::size_t frame_bytes) {
  return (length + frame_bytes - 1) / frame_bytes;
}

void unpack_le(std::uint64_t value, std::size_t count, std::uint8_t* out) {
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = static_cast<std::uint8_t>(value >> (8 * i));
  }
}

}  // namespace

UpdateServer::UpdateServer(hw::ImageFlash& flash, node::CanPort& port, std::uint16_t board_id,
                           Version bootloader_version)
    : flash_(&flash), port_(&port), board_id_(board_id), version_(bootloader_version) {
  reset_block();
}

void UpdateServer::reset_block() {
  for (auto& word : received_) {
    word = 0;
  }
  for (auto& byte : buffer_) {
    byte = 0xFF;
  }
}

std::size_t UpdateServer::block_length(std::uint16_t block) const {
  const std::size_t start = std::size_t{block} * kBlockBytes;
  if (start >= image_size_) {
    return 0;
  }
  const std::size_t rest = image_size_ - start;
  return rest < kBlockBytes ? rest : kBlockBytes;
}

void UpdateServer::on_frame(const can::Frame& frame) {
  const std::uint32_t base = frame.id & ~can::kNodeIdMask;
  if ((frame.id & can::kNodeIdMask) != port_->node_id()) {
    return;
  }
  if (base == can::BootCommand::kInfo.base_id) {
    can::BootCommand c{};
    if (can::decode(frame, c).ok()) on_command(c);
  } else if (base == can::BootData::kInfo.base_id) {
    can::BootData d{};
    if (!can::decode(frame, d).ok()) return;
    std::uint8_t bytes[kFdFrameBytes];
    const std::uint64_t words[7] = {d.data0, d.data1, d.data2, d.data3, d.data4, d.data5, d.data6};
    for (std::size_t w = 0; w < 7; ++w) {
      unpack_le(words[w], 8, bytes + 8 * w);
    }
    unpack_le(d.data7, 4, bytes + 56);
    on_data(d.block, d.frame, bytes, kFdFrameBytes);
  } else if (base == can::BootDataClassic::kInfo.base_id) {
    can::BootDataClassic d{};
    if (!can::decode(frame, d).ok()) return;
    // The frame carries the block's low 8 bits: it belongs to the expected block if they match.
    const auto block = static_cast<std::uint16_t>((next_block_ & 0xFF00u) | d.block_lsb);
    std::uint8_t bytes[kClassicFrameBytes];
    unpack_le(d.data, kClassicFrameBytes, bytes);
    on_data(block, d.frame, bytes, kClassicFrameBytes);
  }
}

void UpdateServer::on_data(std::uint16_t block, std::uint8_t frame, const std::uint8_t* bytes,
                           std::size_t frame_bytes) {
  const std::size_t length = block_length(block);
  const bool receiving = state_ == BootState::kErased || state_ == BootState::kReceiving;
  if (!receiving || block != next_block_ || length == 0 ||
      frame >= frames_for(length, frame_bytes)) {
    ++counters_.stray_frames;
    return;
  }
  if (frame_bytes != frame_bytes_) {
    // The host switched framing (FD <-> classic): start the block over.
    reset_block();
    frame_bytes_ = frame_bytes;
  }
  ++counters_.data_frames;
  const std::size_t at = std::size_t{frame} * frame_bytes;
  const std::size_t n = length - at < frame_bytes ? length - at : frame_bytes;
  for (std::size_t i = 0; i < n; ++i) {
    buffer_[at + i] = bytes[i];
  }
  received_[frame / 32] |= 1u << (frame % 32);
  state_ = BootState::kReceiving;
}

BootResult UpdateServer::begin(std::uint16_t board_id, std::uint32_t size) {
  if (board_id != board_id_) return BootResult::kWrongBoard;
  if (size > flash_->slot_size()) return BootResult::kTooLarge;
  if (size <= kHeaderRegionBytes) return BootResult::kBadImage;
  image_size_ = size;
  next_block_ = 0;
  reset_block();
  state_ = BootState::kIdle;
  return BootResult::kOk;
}

BootResult UpdateServer::close_block(std::uint16_t block, std::uint32_t crc, std::uint32_t& value) {
  value = std::uint32_t{next_block_} * kBlockBytes;
  if (state_ != BootState::kErased && state_ != BootState::kReceiving) return BootResult::kBadState;
  if (block < next_block_) return BootResult::kOk;  // written already: the ack was lost
  const std::size_t length = block_length(block);
  if (block > next_block_ || length == 0) return BootResult::kBadBlock;
  const std::size_t frames = frames_for(length, frame_bytes_);
  for (std::size_t f = 0; f < frames; ++f) {
    if ((received_[f / 32] & (1u << (f % 32))) == 0u) {
      ++counters_.block_retries;
      return BootResult::kBlockIncomplete;
    }
  }
  if (node::crc32(buffer_, length) != crc) {
    ++counters_.block_retries;
    reset_block();
    return BootResult::kCrcError;
  }
  if (!flash_->program(std::size_t{block} * kBlockBytes, buffer_, length)) {
    return BootResult::kFlashError;
  }
  ++counters_.blocks_written;
  ++next_block_;
  value = std::uint32_t{next_block_} * kBlockBytes;
  reset_block();
  return BootResult::kOk;
}

BootResult UpdateServer::verify(std::uint32_t crc, std::uint32_t& value) {
  if (state_ != BootState::kReceiving || block_length(next_block_) != 0) {
    return BootResult::kBadState;  // not every block written yet
  }
  if (!flash_crc32(*flash_, 0, image_size_, value)) return BootResult::kFlashError;
  const ImageCheck check = check_image(*flash_, board_id_, false);
  if (value != crc || check.status != ImageStatus::kValid ||
      check.header.payload_size + kHeaderRegionBytes != image_size_) {
    return BootResult::kVerifyFailed;
  }
  state_ = BootState::kVerified;
  return BootResult::kOk;
}

BootResult UpdateServer::commit() {
  if (state_ != BootState::kVerified) return BootResult::kBadState;
  const std::uint8_t zero[4] = {0, 0, 0, 0};
  if (!flash_->program(kCommitOffset, zero, sizeof zero)) return BootResult::kFlashError;
  state_ = BootState::kCommitted;
  return BootResult::kOk;
}

std::uint32_t UpdateServer::query(std::uint16_t selector) {
  switch (static_cast<QuerySelector>(selector)) {
    case QuerySelector::kSlotSize:
      return static_cast<std::uint32_t>(flash_->slot_size());
    case QuerySelector::kBoardId:
      return board_id_;
    case QuerySelector::kBootloaderVersion:
      return version_.packed();
    case QuerySelector::kImageVersion: {
      const ImageCheck c = check_image(*flash_, board_id_, true);
      return c.status == ImageStatus::kValid ? c.header.version.packed() : 0xFFFFFFFFu;
    }
    case QuerySelector::kImageStatus:
      return static_cast<std::uint32_t>(check_image(*flash_, board_id_, true).status);
  }
  return 0xFFFFFFFFu;
}

void UpdateServer::on_command(const can::BootCommand& c) {
  std::uint32_t value = 0;
  BootResult result = BootResult::kOk;
  // A boot request holds only until the next command that may change the slot: a boot followed
  // by a new update (erase) in the same poll must not leave for the erased image.
  if (c.boot_op != BootOp::kQuery && c.boot_op != BootOp::kBoot) {
    boot_requested_ = false;
  }
  switch (c.boot_op) {
    case BootOp::kQuery:
      value = query(c.arg16);
      break;
    case BootOp::kBegin:
      result = begin(c.arg16, c.arg32);
      break;
    case BootOp::kErase:
      if (image_size_ == 0) {
        result = BootResult::kBadState;
      } else if (!flash_->erase_range(0, image_size_)) {
        result = BootResult::kFlashError;
      } else {
        next_block_ = 0;
        reset_block();
        state_ = BootState::kErased;
      }
      break;
    case BootOp::kBlock:
      result = close_block(c.arg16, c.arg32, value);
      break;
    case BootOp::kVerify:
      result = verify(c.arg32, value);
      break;
    case BootOp::kCommit:
      result = commit();
      break;
    case BootOp::kBoot: {
      const bool valid = check_image(*flash_, board_id_, true).status == ImageStatus::kValid;
      result = valid ? BootResult::kOk : BootResult::kBadImage;
      boot_requested_ = valid;
      break;
    }
    case BootOp::kAbort:
      state_ = BootState::kIdle;
      image_size_ = 0;
      next_block_ = 0;
      reset_block();
      break;
  }
  respond(c.boot_op, result, value);
}

void UpdateServer::respond(BootOp op, BootResult result, std::uint32_t value) {
  can::BootResponse r{};
  r.boot_op = op;
  r.boot_state = state_;
  r.boot_result = result;
  r.next_block = next_block_;
  r.value = value;
  port_->send(r);
}

}  // namespace plantar::boot
