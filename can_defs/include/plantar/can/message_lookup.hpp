// The protocol's messages looked up by base id (the CAN id with the node bits cleared), from the
// DBC-generated table: one lookup for every "what does the DBC say of this frame" question.
#pragma once

#include <cstdint>

#include <plantar/can/messages.hpp>

namespace plantar::can {

// nullptr when no message has this base id.
constexpr const MessageInfo* find_message(std::uint32_t base_id) noexcept {
  for (const MessageInfo& m : kMessages) {
    if (m.base_id == base_id) return &m;
  }
  return nullptr;
}

}  // namespace plantar::can
