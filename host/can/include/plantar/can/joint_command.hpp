// The host's side of the impedance command (can_defs/README.md, "Impedance command"): turns
// plantard's per-joint targets into one JointCommandGroup in impedance mode, checking them first
// so that a bad value never reaches the bus and never costs the other joints their frame.
//
//   JointCommandGroup g{};
//   const ImpedanceGroupResult r = make_impedance_group(targets, g);
//   if (r.status.ok()) { g.alive_counter = counter.next(); encode(g, frame, group); }
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include <plantar/can/joint_command_group.hpp>
#include <plantar/can/messages.hpp>

namespace plantar::can {

// One joint's impedance target: tau = kp (q_ref - q) + kd (dq_ref - dq) + tau_ff on the drive.
struct JointImpedanceTarget {
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double torque_ff_Nm = 0.0;
  double kp_Nm_per_rad = 0.0;
  double kd_Nms_per_rad = 0.0;
};

struct ImpedanceGroupResult {
  // ok, or kOutOfRange with the JointCommandGroup signal index of the first refused field (a
  // non-finite value or a negative gain): the message is then left as it was.
  Status status{};
  // Fields saturated to the DBC's [min|max] (the drive clamps further to its own limits).
  std::uint32_t clamped_fields = 0;
};

// Fills every slot of `g` and sets its mode to impedance. A slot without a target (nullopt)
// is sent as all zeros, which a drive in impedance mode takes as zero torque: leave only
// slots empty whose drive is not enabled (it refuses the command).
ImpedanceGroupResult make_impedance_group(
    const std::array<std::optional<JointImpedanceTarget>, kJointGroupSlots>& targets,
    JointCommandGroup& g);

}  // namespace plantar::can
