// libFuzzer: the DDS command path's validation (host/plantard CommandGate) under arbitrary
// JointCommands: the input is a script of operations - a command (names from the configured
// joints or arbitrary, any doubles including NaN, inf and mismatched lengths), time steps, expiry
// and holds. After every operation each joint's target is finite and inside that joint's limits,
// a commanded target changed only through an accepted command that respected the rate limit and
// the position step, and accepted + rejected counts every joint of every command.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "plantar/plantard/command_gate.hpp"
#include "plantar/plantard/config.hpp"

namespace {

using namespace plantar::plantard;

const char* const kConfig = R"(
[daemon]
dds_config = "dds.xml"
command_timeout_s = 0.05
max_command_rate_hz = 500
max_position_step_rad = 0.5
[[bus]]
name = "leg"
interface = "can0"
[[node]]
bus = "leg"
id = 1
type = "motor_driver"
joint = "hip"
position_min_rad = -0.5
position_max_rad = 0.5
[[node]]
bus = "leg"
id = 2
type = "motor_driver"
joint = "knee"
position_min_rad = 0.0
position_max_rad = 2.2
velocity_max_rad_s = 3.0
torque_max_Nm = 50
[[node]]
bus = "leg"
id = 3
type = "imu_board"
foot = "left"
)";

const PlantardConfig& config() {
  static const PlantardConfig c = parse_config(kConfig, "/fuzz/plantard.toml");
  return c;
}

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  double number() {
    // Half the time a value near the limits (a raw double is almost never inside them).
    const std::uint8_t how = byte();
    if (how < 128) return (static_cast<int>(byte()) - 128) / 40.0;
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = (bits << 8) | byte();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::string name() {
    const std::uint8_t which = byte();
    if (which % 8 == 0) return "hip";
    if (which % 8 == 1) return "knee";
    if (which % 8 == 2) return "";
    std::string s;
    for (std::uint8_t n = byte() % 8; n > 0; --n) s.push_back(static_cast<char>(byte()));
    return s;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

void check_targets(CommandGate& gate) {
  for (const NodeConfig& n : config().nodes) {
    if (n.kind != NodeKind::kMotorDriver) continue;
    const JointTarget* t = gate.target(n.joint);
    if (t == nullptr) std::abort();
    if (!t->commanded && !t->holding_latched) continue;
    const JointLimits& l = n.limits;
    if (!std::isfinite(t->position_rad) || !std::isfinite(t->velocity_rad_s) ||
        !std::isfinite(t->torque_ff_Nm) || std::fabs(t->velocity_rad_s) > l.velocity_max_rad_s ||
        std::fabs(t->torque_ff_Nm) > l.torque_max_Nm) {
      std::abort();
    }
    if (t->commanded &&
        (t->position_rad < l.position_min_rad || t->position_rad > l.position_max_rad)) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const PlantardConfig& cfg = config();
  CommandGate gate(cfg);
  Input in(data, size);
  std::int64_t now_ns = 1'000'000'000;
  std::uint64_t joints_seen = 0;
  const double step_limit = cfg.daemon.max_position_step_rad;
  const auto min_interval_ns = static_cast<std::int64_t>(1e9 / cfg.daemon.max_command_rate_hz);
  while (!in.empty()) {
    const std::uint8_t op = in.byte();
    if (op % 4 == 0) {
      JointCommandView c;
      const std::size_t n = in.byte() % 4;
      for (std::size_t i = 0; i < n; ++i) c.names.push_back(in.name());
      const std::uint8_t shape = in.byte();
      const std::size_t np = shape % 8 == 0 ? n + 1 : n;  // sometimes a length mismatch
      for (std::size_t i = 0; i < np; ++i) c.position_rad.push_back(in.number());
      if ((shape & 0x10) != 0) {
        for (std::size_t i = 0; i < n; ++i) c.velocity_rad_s.push_back(in.number());
      }
      if ((shape & 0x20) != 0) {
        for (std::size_t i = 0; i < n; ++i) c.torque_ff_Nm.push_back(in.number());
      }
      // What the previous targets were, to check the rate limit and the step on acceptance.
      std::vector<JointTarget> before;
      for (const std::string& name : c.names) {
        const JointTarget* t = gate.target(name);
        before.push_back(t != nullptr ? *t : JointTarget{});
      }
      const std::uint64_t counted = gate.accepted() + gate.rejected();
      const std::vector<Rejection> rejections = gate.apply(c, now_ns);
      const bool shape_ok = np == n;
      joints_seen += shape_ok ? n : 1;
      if (gate.accepted() + gate.rejected() != counted + (shape_ok ? n : 1)) std::abort();
      for (std::size_t i = 0; shape_ok && i < n; ++i) {
        const JointTarget* t = gate.target(c.names[i]);
        if (t == nullptr || t->accepted_ns != now_ns || !t->commanded) continue;
        if (t->position_rad != c.position_rad[i]) continue;  // a later entry of the same joint
        const JointTarget& b = before[i];
        if (b.commanded && b.accepted_ns != now_ns && now_ns - b.accepted_ns < min_interval_ns) {
          std::abort();
        }
        if ((b.commanded || b.holding_latched) && b.accepted_ns != now_ns &&
            std::fabs(t->position_rad - b.position_rad) > step_limit) {
          std::abort();
        }
      }
      for (const Rejection& r : rejections) {
        if (r.reason.empty()) std::abort();
      }
    } else if (op % 4 == 1) {
      now_ns += static_cast<std::int64_t>(in.byte()) * 250'000;  // up to 64 ms a step
    } else if (op % 4 == 2) {
      gate.expire(now_ns);
    } else {
      gate.hold(in.byte() % 2 == 0 ? "hip" : "knee", in.number());
    }
    check_targets(gate);
  }
  if (gate.accepted() + gate.rejected() != joints_seen) std::abort();
  return 0;
}
