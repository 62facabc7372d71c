// The ids a node on this board takes from the bus, from the DBC (can::kMessages): every message
// the host sends, addressed to this node id, and the group commands as one range (the node picks
// its group and slot itself). The FDCAN's filters (fdcan.hpp) then reject everything else.
#pragma once

#include <cstdint>

#include "plantar/can/messages.hpp"
#include "plantar/hw/stm32g474/fdcan.hpp"

namespace plantar::hw::stm32g474 {

struct NodeFilters {
  std::uint16_t ids[can::kMessages.size()] = {};
  unsigned count = 0;
  FdcanIdRange groups{};

  bool with_groups = true;

  void apply(FdcanSettings& s) const {
    s.ids = ids;
    s.id_count = count;
    s.ranges = &groups;
    s.range_count = with_groups ? 1u : 0u;
  }
};

// group_commands false: no JointCommandGroup range (an IMU board); its element stays unused.
inline NodeFilters node_filters(std::uint8_t node_id, bool group_commands = true) {
  NodeFilters f{};
  for (const can::MessageInfo& m : can::kMessages) {
    if (m.from_node) continue;
    if (m.base_id == can::JointCommandGroup::kInfo.base_id) {
      f.with_groups = group_commands;
      f.groups = {static_cast<std::uint16_t>(m.base_id + 1u),
                  static_cast<std::uint16_t>(m.base_id | can::kNodeIdMask)};
      continue;
    }
    f.ids[f.count++] =
        static_cast<std::uint16_t>(m.node_addressed ? (m.base_id | node_id) : m.base_id);
  }
  return f;
}

}  // namespace plantar::hw::stm32g474
