// One joint's slot of a JointCommandGroup as a struct (the generated message names each slot's
// signals j0_..j5_): the host fills slots with set_joint_slot, a drive reads its own with
// joint_slot. Header-only, constexpr, firmware subset.
#pragma once

#include <cstddef>

#include <plantar/can/messages.hpp>

namespace plantar::can {

inline constexpr std::size_t kJointGroupSlots = 6;

struct JointSlotCommand {
  float position_rad = 0.0F;
  float velocity_rad_s = 0.0F;
  float torque_ff_Nm = 0.0F;
  float kp_Nm_per_rad = 0.0F;   // impedance mode only
  float kd_Nms_per_rad = 0.0F;  // impedance mode only
};

namespace detail {
using GroupField = float JointCommandGroup::*;
inline constexpr GroupField kSlotFields[kJointGroupSlots][5] = {
    {&JointCommandGroup::j0_position_rad, &JointCommandGroup::j0_velocity_rad_s,
     &JointCommandGroup::j0_torque_ff_Nm, &JointCommandGroup::j0_kp_Nm_per_rad,
     &JointCommandGroup::j0_kd_Nms_per_rad},
    {&JointCommandGroup::j1_position_rad, &JointCommandGroup::j1_velocity_rad_s,
     &JointCommandGroup::j1_torque_ff_Nm, &JointCommandGroup::j1_kp_Nm_per_rad,
     &JointCommandGroup::j1_kd_Nms_per_rad},
    {&JointCommandGroup::j2_position_rad, &JointCommandGroup::j2_velocity_rad_s,
     &JointCommandGroup::j2_torque_ff_Nm, &JointCommandGroup::j2_kp_Nm_per_rad,
     &JointCommandGroup::j2_kd_Nms_per_rad},
    {&JointCommandGroup::j3_position_rad, &JointCommandGroup::j3_velocity_rad_s,
     &JointCommandGroup::j3_torque_ff_Nm, &JointCommandGroup::j3_kp_Nm_per_rad,
     &JointCommandGroup::j3_kd_Nms_per_rad},
    {&JointCommandGroup::j4_position_rad, &JointCommandGroup::j4_velocity_rad_s,
     &JointCommandGroup::j4_torque_ff_Nm, &JointCommandGroup::j4_kp_Nm_per_rad,
     &JointCommandGroup::j4_kd_Nms_per_rad},
    {&JointCommandGroup::j5_position_rad, &JointCommandGroup::j5_velocity_rad_s,
     &JointCommandGroup::j5_torque_ff_Nm, &JointCommandGroup::j5_kp_Nm_per_rad,
     &JointCommandGroup::j5_kd_Nms_per_rad},
};
}  // namespace detail

// slot must be < kJointGroupSlots (a larger one reads/writes nothing).
constexpr JointSlotCommand joint_slot(const JointCommandGroup& g, std::size_t slot) {
  if (slot >= kJointGroupSlots) return {};
  const auto& f = detail::kSlotFields[slot];
  return {g.*f[0], g.*f[1], g.*f[2], g.*f[3], g.*f[4]};
}

constexpr void set_joint_slot(JointCommandGroup& g, std::size_t slot, const JointSlotCommand& c) {
  if (slot >= kJointGroupSlots) return;
  const auto& f = detail::kSlotFields[slot];
  g.*f[0] = c.position_rad;
  g.*f[1] = c.velocity_rad_s;
  g.*f[2] = c.torque_ff_Nm;
  g.*f[3] = c.kp_Nm_per_rad;
  g.*f[4] = c.kd_Nms_per_rad;
}

}  // namespace plantar::can
