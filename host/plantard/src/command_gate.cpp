#include "plantar/plantard/command_gate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace plantar::plantard {
namespace {

std::string outside(const char* what, double value, double lo, double hi) {
  std::ostringstream m;
  m << what << " " << value << " outside [" << lo << ", " << hi << "]";
  return m.str();
}

}  // namespace

CommandGate::CommandGate(const PlantardConfig& config) : config_(&config) {
  for (const NodeConfig& n : config.nodes) {
    if (n.kind == NodeKind::kMotorDriver) {
      joints_.push_back(&n);
      targets_.emplace_back();
    }
  }
}

JointTarget* CommandGate::target(const std::string& joint) {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i]->joint == joint) return &targets_[i];
  }
  return nullptr;
}

std::string CommandGate::check(const NodeConfig& joint, const JointTarget& previous, double p,
                               double v, double t, std::int64_t now_ns) const {
  const JointLimits& l = joint.limits;
  if (!std::isfinite(p) || !std::isfinite(v) || !std::isfinite(t)) return "not finite";
  if (p < l.position_min_rad || p > l.position_max_rad) {
    return outside("position_rad", p, l.position_min_rad, l.position_max_rad);
  }
  if (std::fabs(v) > l.velocity_max_rad_s) {
    return outside("velocity_rad_s", v, -l.velocity_max_rad_s, l.velocity_max_rad_s);
  }
  if (std::fabs(t) > l.torque_max_Nm) {
    return outside("torque_ff_Nm", t, -l.torque_max_Nm, l.torque_max_Nm);
  }
  const DaemonConfig& d = config_->daemon;
  if (previous.commanded) {
    const auto min_interval_ns = static_cast<std::int64_t>(1e9 / d.max_command_rate_hz);
    if (now_ns - previous.accepted_ns < min_interval_ns) return "rate limit exceeded";
  }
  if ((previous.commanded || previous.holding_latched) &&
      std::fabs(p - previous.position_rad) > d.max_position_step_rad) {
    std::ostringstream m;
    m << "position step " << std::fabs(p - previous.position_rad) << " rad exceeds "
      << d.max_position_step_rad;
    return m.str();
  }
  return "";
}

bool CommandGate::well_formed(const JointCommandView& c) {
  const std::size_t n = c.names.size();
  return c.position_rad.size() == n && (c.velocity_rad_s.empty() || c.velocity_rad_s.size() == n) &&
         (c.torque_ff_Nm.empty() || c.torque_ff_Nm.size() == n);
}

std::vector<Rejection> CommandGate::apply(const JointCommandView& c, std::int64_t now_ns) {
  std::vector<Rejection> rejections;
  const std::size_t n = c.names.size();
  if (!well_formed(c)) {
    ++rejected_;
    return {{"", "name, position_rad, velocity_rad_s and torque_ff_Nm lengths differ"}};
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(
        std::find_if(joints_.begin(), joints_.end(),
                     [&](const NodeConfig* j) { return j->joint == c.names[i]; }) -
        joints_.begin());
    if (k == joints_.size()) {
      rejections.push_back({c.names[i], "unknown joint"});
      ++rejected_;
      continue;
    }
    const double v = c.velocity_rad_s.empty() ? 0.0 : c.velocity_rad_s[i];
    const double t = c.torque_ff_Nm.empty() ? 0.0 : c.torque_ff_Nm[i];
    const std::string why = check(*joints_[k], targets_[k], c.position_rad[i], v, t, now_ns);
    if (!why.empty()) {
      rejections.push_back({c.names[i], why});
      ++rejected_;
      continue;
    }
    targets_[k] = {c.position_rad[i], v, t, now_ns, true, false};
    ++accepted_;
  }
  return rejections;
}

void CommandGate::expire(std::int64_t now_ns) {
  const auto timeout_ns = static_cast<std::int64_t>(config_->daemon.command_timeout_s * 1e9);
  for (JointTarget& t : targets_) {
    if (t.commanded && now_ns - t.accepted_ns > timeout_ns) {
      t.commanded = false;
      t.holding_latched = false;  // re-latched from the next feedback
      t.velocity_rad_s = 0;
      t.torque_ff_Nm = 0;
    }
  }
}

void CommandGate::hold(const std::string& joint, double position_rad) {
  // A position that is not a number is no place to hold (the drive would get it as a target).
  if (!std::isfinite(position_rad)) return;
  JointTarget* t = target(joint);
  if (t != nullptr && !t->commanded && !t->holding_latched) {
    t->position_rad = position_rad;
    t->holding_latched = true;
  }
}

}  // namespace plantar::plantard
