#include "plantar/can/joint_command.hpp"

#include <cmath>

namespace plantar::can {
namespace {

// Signal index of slot `slot`'s field `field` (0 position, 1 velocity, 2 torque_ff, 3 kp, 4 kd):
// the DBC lists crc, alive_counter, mode, then position/velocity/torque_ff of j0..j5, then
// kp/kd of j0..j5.
constexpr std::uint8_t signal_index(std::size_t slot, std::size_t field) {
  return static_cast<std::uint8_t>(field < 3 ? 3 + 3 * slot + field : 21 + 2 * slot + (field - 3));
}
static_assert(JointCommandGroup::kSignals[signal_index(5, 2)].name == "j5_torque_ff_Nm");
static_assert(JointCommandGroup::kSignals[signal_index(0, 3)].name == "j0_kp_Nm_per_rad");
static_assert(JointCommandGroup::kSignals[signal_index(5, 4)].name == "j5_kd_Nms_per_rad");

// The value, saturated to the signal's [min|max] (counted when it had to be).
float saturate(double value, const SignalInfo& s, std::uint32_t& clamped) {
  if (value < s.minimum || value > s.maximum) {
    ++clamped;
    value = value < s.minimum ? s.minimum : s.maximum;
  }
  return static_cast<float>(value);
}

}  // namespace

ImpedanceGroupResult make_impedance_group(
    const std::array<std::optional<JointImpedanceTarget>, kJointGroupSlots>& targets,
    JointCommandGroup& g) {
  ImpedanceGroupResult result;
  for (std::size_t slot = 0; slot < targets.size(); ++slot) {
    if (!targets[slot]) continue;
    const JointImpedanceTarget& t = *targets[slot];
    const double fields[5] = {t.position_rad, t.velocity_rad_s, t.torque_ff_Nm, t.kp_Nm_per_rad,
                              t.kd_Nms_per_rad};
    for (std::size_t f = 0; f < 5; ++f) {
      if (!std::isfinite(fields[f]) || (f >= 3 && fields[f] < 0.0)) {
        result.status = {Error::kOutOfRange, signal_index(slot, f)};
        return result;
      }
    }
  }
  JointCommandGroup out = g;
  out.mode = Mode::kImpedance;
  for (std::size_t slot = 0; slot < targets.size(); ++slot) {
    JointSlotCommand c{};
    if (targets[slot]) {
      const JointImpedanceTarget& t = *targets[slot];
      const double fields[5] = {t.position_rad, t.velocity_rad_s, t.torque_ff_Nm,
                                t.kp_Nm_per_rad, t.kd_Nms_per_rad};
      float v[5];
      for (std::size_t f = 0; f < 5; ++f) {
        v[f] = saturate(fields[f], JointCommandGroup::kSignals[signal_index(slot, f)],
                        result.clamped_fields);
      }
      c = {v[0], v[1], v[2], v[3], v[4]};
    }
    set_joint_slot(out, slot, c);
  }
  g = out;
  return result;
}

}  // namespace plantar::can
