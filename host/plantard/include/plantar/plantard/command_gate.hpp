// The command path's checks, DDS -> CAN: a JointCommand is taken joint by joint; a joint's
// target is accepted only if the joint is known, the values finite and inside that joint's
// limits, the command not faster than max_command_rate_hz and not further than
// max_position_step_rad from the previous target. A rejected joint keeps its previous target
// (nothing is sent for it that was not sent before) and the rejection is reported. A joint
// whose commands stop for command_timeout_s holds where it is.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "plantar/plantard/config.hpp"

namespace plantar::plantard {

struct JointTarget {
  double position_rad = 0;
  double velocity_rad_s = 0;
  double torque_ff_Nm = 0;
  std::int64_t accepted_ns = 0;
  bool commanded = false;  // by DDS (false: holding)
  bool holding_latched = false;
};

struct Rejection {
  std::string joint;
  std::string reason;
};

struct JointCommandView {
  std::vector<std::string> names;
  std::vector<double> position_rad;
  std::vector<double> velocity_rad_s;  // empty: 0
  std::vector<double> torque_ff_Nm;    // empty: 0
};

class CommandGate {
 public:
  explicit CommandGate(const PlantardConfig& config);

  std::vector<Rejection> apply(const JointCommandView& command, std::int64_t now_ns);
  // Names and values line up (velocity and torque may be empty: 0); apply() rejects otherwise.
  static bool well_formed(const JointCommandView& command);
  // Targets of joints whose commands timed out become "hold here" (latched from the feedback).
  void expire(std::int64_t now_ns);
  // Latches position_rad as a joint's hold target unless it is commanded or latched already; a
  // non-finite position is ignored.
  void hold(const std::string& joint, double position_rad);

  JointTarget* target(const std::string& joint);
  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t rejected() const { return rejected_; }

 private:
  std::string check(const NodeConfig& joint, const JointTarget& previous, double p, double v,
                    double t, std::int64_t now_ns) const;

  const PlantardConfig* config_;
  std::vector<const NodeConfig*> joints_;
  std::vector<JointTarget> targets_;
  std::uint64_t accepted_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace plantar::plantard
