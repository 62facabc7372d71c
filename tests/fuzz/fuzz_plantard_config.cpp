// libFuzzer: arbitrary text as plantard's TOML configuration (host/plantard config.hpp). The
// loader either throws ConfigError or returns a configuration that keeps every promise of
// config.hpp: each node on a declared bus, ids 1..63 unique per bus, joint names unique, limits
// ordered, rates and timeouts inside their documented ranges, the MPC sections' too.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <utility>

#include "plantar/plantard/config.hpp"

namespace {

using namespace plantar::plantard;

bool in(double v, double lo, double hi) {
  return v >= lo && v <= hi;
}

void check(const PlantardConfig& c) {
  const DaemonConfig& d = c.daemon;
  if (!in(d.tick_hz, 10, 4000) || !in(d.heartbeat_timeout_periods, 2, 100) ||
      !in(d.command_timeout_s, 0.002, 10) || !in(d.max_command_rate_hz, 1, 10000) ||
      !in(d.max_position_step_rad, 0.001, 6.3) || d.log_rotate_bytes < (1ull << 20) ||
      c.buses.empty()) {
    std::abort();
  }
  std::set<std::string> bus_names;
  for (const BusConfig& b : c.buses) {
    if (!bus_names.insert(b.name).second) std::abort();
  }
  std::set<std::pair<std::string, int>> ids;
  std::set<std::string> joints;
  for (const NodeConfig& n : c.nodes) {
    if (c.bus(n.bus) == nullptr || n.id < 1 || n.id > 63 || !ids.insert({n.bus, n.id}).second) {
      std::abort();
    }
    if (n.kind == NodeKind::kMotorDriver) {
      const JointLimits& l = n.limits;
      if (!joints.insert(n.joint).second || !(l.position_min_rad < l.position_max_rad) ||
          !in(l.position_min_rad, -3.2, 3.2) || !in(l.position_max_rad, -3.2, 3.2) ||
          !in(l.velocity_max_rad_s, 0.01, 20) || !in(l.torque_max_Nm, 0, 400)) {
        std::abort();
      }
    } else if (n.foot != "left" && n.foot != "right") {
      std::abort();
    }
  }
  if (c.walking_mpc && (!in(c.walking_mpc->rate_hz, 1, 1000) || c.walking_mpc->knots < 0 ||
                        c.walking_mpc->knots > 200 || c.walking_mpc->gait.empty())) {
    std::abort();
  }
  if (const auto& i = c.impact_mpc) {
    if (!in(i->rate_hz, 1, 1000) || !in(i->mpc.horizon_steps, 2, 200) ||
        !in(i->material.stiffness_N_per_m, 1, 1e9) || !in(i->material.damping_Ns_per_m, 0, 1e7) ||
        !in(i->material.effective_mass_kg, 1e-3, 1e4) || !in(i->max_penetration_m, 1e-5, 1) ||
        !in(i->max_force_N, 1e-3, 1e5) || !(i->mpc.desired_force_N <= i->max_force_N)) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const bool sim = size % 2 == 1;  // both ways of reading the buses, from one parse per input
  try {
    check(parse_config(text, "/etc/plantar/plantard.toml", sim));
  } catch (const ConfigError& e) {
    if (e.what()[0] == '\0') std::abort();
  }
  return 0;
}
