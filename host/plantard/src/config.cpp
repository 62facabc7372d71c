#include "plantar/plantard/config.hpp"

#include "plantar/sole/errors.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>

namespace plantar::plantard {
namespace {

class Table {
 public:
  Table(const toml::table& t, std::string where, std::string file)
      : t_(t), where_(std::move(where)), file_(std::move(file)) {}

  // Every key of the table must be one of `allowed`.
  void only(std::initializer_list<std::string_view> allowed) const {
    const std::set<std::string_view> ok(allowed);
    for (const auto& [key, value] : t_) {
      if (!ok.count(key.str())) fail(std::string(key.str()), "unknown key");
    }
  }
  template <typename T>
  T get(std::string_view key) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) fail(std::string(key), "missing");
    return as<T>(*n, key);
  }
  template <typename T>
  T get_or(std::string_view key, T fallback) const {
    const toml::node* n = t_.get(key);
    return n == nullptr ? fallback : as<T>(*n, key);
  }
  double number(std::string_view key, double fallback, double lo, double hi) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) return fallback;
    const auto v = n->value<double>();
    if (!v) fail(std::string(key), "must be a number");
    if (!(*v >= lo && *v <= hi)) {
      std::ostringstream m;
      m << "is " << *v << ", must be in [" << lo << ", " << hi << "]";
      fail(std::string(key), m.str());
    }
    return *v;
  }
  double required_number(std::string_view key, double lo, double hi) const {
    if (t_.get(key) == nullptr) fail(std::string(key), "missing");
    return number(key, 0, lo, hi);
  }
  // A whole number in [lo, hi]: ids, rates and counts (1.5 is an error, not 1).
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi) const {
    const toml::node* n = t_.get(key);
    if (n == nullptr) return fallback;
    if (!n->is_integer()) fail(std::string(key), "must be an integer");
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi) {
      fail(std::string(key), "is " + std::to_string(v) + ", must be in [" + std::to_string(lo) +
                                 ", " + std::to_string(hi) + "]");
    }
    return v;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(file_ + ": " + where_ + (where_.empty() ? "" : ".") + key + ": " + what);
  }
  const toml::table& raw() const { return t_; }
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  template <typename T>
  T as(const toml::node& n, std::string_view key) const {
    const auto v = n.value<T>();
    if (!v) fail(std::string(key), "has the wrong type");
    return *v;
  }
  const toml::table& t_;
  std::string where_;
  std::string file_;
};

std::vector<const toml::table*> array_of_tables(const toml::table& root, std::string_view key,
                                                const std::string& file) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr)
    throw ConfigError(file + ": " + std::string(key) + ": must be [[" + std::string(key) +
                      "]] tables");
  for (const toml::node& e : *a) {
    if (!e.is_table())
      throw ConfigError(file + ": " + std::string(key) + ": must be [[" + std::string(key) +
                        "]] tables");
    out.push_back(e.as_table());
  }
  return out;
}

DaemonConfig parse_daemon(const Table& t, const std::filesystem::path& base) {
  t.only({"dds_config", "log_dir", "log_rotate_mb", "tick_hz", "imu_publish_hz",
          "heartbeat_timeout_periods", "enable_on_start", "command_timeout_s",
          "max_command_rate_hz", "max_position_step_rad"});
  DaemonConfig d;
  d.dds_config = base / t.get<std::string>("dds_config");
  d.log_dir = t.get_or<std::string>("log_dir", "out/plantard");
  d.log_rotate_bytes = static_cast<std::uint64_t>(t.integer("log_rotate_mb", 64, 1, 65536)) << 20;
  d.tick_hz = static_cast<int>(t.integer("tick_hz", 1000, 10, 4000));
  d.imu_publish_hz = static_cast<int>(t.integer("imu_publish_hz", 100, 1, 500));
  d.heartbeat_timeout_periods = static_cast<int>(t.integer("heartbeat_timeout_periods", 3, 2, 100));
  d.enable_on_start = t.get_or<bool>("enable_on_start", false);
  d.command_timeout_s = t.number("command_timeout_s", 0.05, 0.002, 10);
  d.max_command_rate_hz = t.number("max_command_rate_hz", 1000, 1, 10000);
  d.max_position_step_rad = t.number("max_position_step_rad", 0.5, 0.001, 6.3);
  return d;
}

NodeConfig parse_node(const Table& t, const PlantardConfig& cfg) {
  t.only({"bus", "id", "type", "joint", "foot", "position_min_rad", "position_max_rad",
          "velocity_max_rad_s", "torque_max_Nm", "board"});
  NodeConfig n;
  n.bus = t.get<std::string>("bus");
  if (cfg.bus(n.bus) == nullptr) t.fail("bus", "'" + n.bus + "' is not a declared [[bus]]");
  // The node's board (optional). The STM32F405's bxCAN is classic CAN only: on an FD bus it
  // answers every FD frame with an error frame and can take the bus down (hw/mcu/stm32g474).
  const std::string board = t.get_or<std::string>("board", "");
  if (!board.empty() && board != "stm32f405" && board != "stm32g474") {
    t.fail("board", "must be \"stm32f405\" or \"stm32g474\", not \"" + board + "\"");
  }
  if (board == "stm32f405" && cfg.bus(n.bus)->fd) {
    t.fail("board", "\"stm32f405\" is classic-CAN only and cannot join the FD bus '" + n.bus +
                        "' (give it a classic bus: fd = false)");
  }
  n.id = static_cast<std::uint8_t>(t.integer("id", 0, 1, 63));
  if (t.raw().get("id") == nullptr) t.fail("id", "missing");
  const std::string type = t.get<std::string>("type");
  if (type == "motor_driver") {
    n.kind = NodeKind::kMotorDriver;
    n.joint = t.get<std::string>("joint");
    n.limits.position_min_rad = t.number("position_min_rad", -2.5, -3.2, 3.2);
    n.limits.position_max_rad = t.number("position_max_rad", 2.5, -3.2, 3.2);
    if (n.limits.position_min_rad >= n.limits.position_max_rad) {
      t.fail("position_min_rad", "must be below position_max_rad");
    }
    n.limits.velocity_max_rad_s = t.number("velocity_max_rad_s", 1.5, 0.01, 20);
    n.limits.torque_max_Nm = t.number("torque_max_Nm", 100, 0, 400);
  } else if (type == "imu_board") {
    n.kind = NodeKind::kImuBoard;
    n.foot = t.get<std::string>("foot");
    if (n.foot != "left" && n.foot != "right") t.fail("foot", "must be \"left\" or \"right\"");
  } else {
    t.fail("type", "must be \"motor_driver\" or \"imu_board\", not \"" + type + "\"");
  }
  return n;
}

SoftFootSchedule parse_softfoot(const Table& t, const std::filesystem::path& base) {
  t.only({"model", "rate_hz", "settle_s", "calibration_s", "calibration_dir"});
  SoftFootSchedule s;
  s.model = base / t.get<std::string>("model");
  if (t.raw().get("calibration_dir") != nullptr) s.calibration_dir = base / t.get<std::string>("calibration_dir");
  s.rate_hz = t.number("rate_hz", 100, 1, 500);
  s.settle_s = t.number("settle_s", 0.5, 0, 60);
  s.calibration_s = t.number("calibration_s", 1.0, 0.01, 60);
  return s;
}

SoleSchedule parse_sole(const Table& t, const std::filesystem::path& base) {
  t.only({"config", "material", "rate_hz"});
  SoleSchedule s;
  s.config = base / t.get<std::string>("config");
  s.material = t.get_or<std::string>("material", "");
  s.rate_hz = t.number("rate_hz", 200, 1, 1000);
  return s;
}

// `enabled = false` (default true) leaves a section configured but off.
bool enabled(const Table& t) {
  return t.get_or<bool>("enabled", true);
}

WalkingMpcSchedule parse_walking_mpc(const Table& t, const std::filesystem::path& base) {
  t.only({"enabled", "gait", "rate_hz", "knots"});
  WalkingMpcSchedule s;
  s.gait = base / t.get<std::string>("gait");
  s.rate_hz = t.number("rate_hz", 50, 1, 1000);
  s.knots = static_cast<int>(t.integer("knots", 0, 1, 200));
  return s;
}

ImpactMpcSchedule parse_impact_mpc(const Table& t) {
  t.only({"enabled", "rate_hz", "horizon_steps", "dt_s", "desired_force_N", "force_scale_N",
          "effort_weight", "stiffness_N_per_m", "damping_Ns_per_m", "effective_mass_kg",
          "max_penetration_m", "max_velocity_mps", "max_deceleration_mps2", "max_force_N"});
  ImpactMpcSchedule s;
  s.rate_hz = t.number("rate_hz", 20, 1, 1000);
  s.mpc.horizon_steps = static_cast<int>(t.integer("horizon_steps", 20, 2, 200));
  s.mpc.dt_s = t.number("dt_s", 0.025, 1e-4, 1);
  s.mpc.desired_force_N = t.number("desired_force_N", 100, 0, 1e5);
  s.mpc.force_scale_N = t.number("force_scale_N", 100, 1e-3, 1e5);
  s.mpc.effort_weight = t.number("effort_weight", 1e-4, 1e-12, 1e3);
  // The ground has no default: it is what the robot walks on.
  s.material.stiffness_N_per_m = t.required_number("stiffness_N_per_m", 1, 1e9);
  s.material.damping_Ns_per_m = t.required_number("damping_Ns_per_m", 0, 1e7);
  s.material.effective_mass_kg = t.required_number("effective_mass_kg", 1e-3, 1e4);
  s.max_penetration_m = t.number("max_penetration_m", 0.02, 1e-5, 1);
  s.max_velocity_mps = t.number("max_velocity_mps", 1.0, 1e-3, 20);
  s.max_deceleration_mps2 = t.number("max_deceleration_mps2", 10, 1e-2, 1e4);
  s.max_force_N = t.number("max_force_N", 400, 1e-3, 1e5);
  if (s.mpc.desired_force_N > s.max_force_N) t.fail("desired_force_N", "must be <= max_force_N");
  return s;
}

template <std::size_t N>
std::array<double, N> fixed_numbers(const Table& t, std::string_view key, double lo, double hi) {
  const toml::node* n = t.raw().get(key);
  const toml::array* a = n == nullptr ? nullptr : n->as_array();
  if (a == nullptr || a->size() != N) t.fail(std::string(key), "must be an array of " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const auto v = (*a)[i].value<double>();
    if (!v || !(*v >= lo && *v <= hi)) {
      t.fail(std::string(key) + "[" + std::to_string(i) + "]",
             "must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out[i] = *v;
  }
  return out;
}

LocomotionSchedule parse_locomotion(const Table& t, const std::filesystem::path& base) {
  t.only({"enabled", "gait", "mode", "steps", "joints", "joint_offsets_rad", "trunk_imu_bus",
          "trunk_imu_node", "trunk_imu_timeout_s", "mpc_state_weights"});
  LocomotionSchedule s;
  s.gait = base / t.get<std::string>("gait");
  s.mode = t.get_or<std::string>("mode", "mpc");
  if (s.mode != "mpc" && s.mode != "vmc") t.fail("mode", "must be \"mpc\" or \"vmc\"");
  s.steps = static_cast<int>(t.integer("steps", 0, 1, 1000));
  const toml::node* j = t.raw().get("joints");
  const toml::array* ja = j == nullptr ? nullptr : j->as_array();
  if (ja == nullptr || ja->size() != 8) t.fail("joints", "must be an array of the 8 joint names");
  for (std::size_t i = 0; i < 8; ++i) {
    const auto name = (*ja)[i].value<std::string>();
    if (!name) t.fail("joints[" + std::to_string(i) + "]", "must be a joint name");
    s.joints[i] = *name;
  }
  s.joint_offsets_rad = fixed_numbers<8>(t, "joint_offsets_rad", -3.2, 3.2);
  s.trunk_imu_bus = t.get<std::string>("trunk_imu_bus");
  s.trunk_imu_node = static_cast<int>(t.integer("trunk_imu_node", 40, 1, 63));
  s.trunk_imu_timeout_s = t.number("trunk_imu_timeout_s", 0.01, 0.002, 1);
  if (t.raw().get("mpc_state_weights") != nullptr) {
    s.mpc_state_weights = fixed_numbers<12>(t, "mpc_state_weights", 0, 1e7);
  }
  return s;
}

}  // namespace

const BusConfig* PlantardConfig::bus(const std::string& name) const {
  for (const BusConfig& b : buses) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

PlantardConfig parse_config(const std::string& text, const std::filesystem::path& origin,
                            bool sim) {
  const std::string file = origin.string();
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << file << ":" << e.source().begin.line << ": " << e.description();
    throw ConfigError(m.str());
  }
  const Table top(root, "", file);
  top.only({"daemon", "softfoot", "sole", "walking_mpc", "impact_mpc", "locomotion", "bus", "node"});
  const toml::table* daemon = root["daemon"].as_table();
  if (daemon == nullptr) top.fail("daemon", "missing [daemon] table");
  PlantardConfig cfg;
  cfg.daemon = parse_daemon(Table(*daemon, "daemon", file), origin.parent_path());
  if (const toml::node* sf = root.get("softfoot")) {
    if (!sf->is_table()) top.fail("softfoot", "must be a [softfoot] table");
    cfg.softfoot = parse_softfoot(Table(*sf->as_table(), "softfoot", file), origin.parent_path());
  }
  if (const toml::node* so = root.get("sole")) {
    if (!so->is_table()) top.fail("sole", "must be a [sole] table");
    cfg.sole = parse_sole(Table(*so->as_table(), "sole", file), origin.parent_path());
  }
  if (const toml::node* w = root.get("walking_mpc")) {
    if (!w->is_table()) top.fail("walking_mpc", "must be a [walking_mpc] table");
    const Table t(*w->as_table(), "walking_mpc", file);
    const WalkingMpcSchedule s = parse_walking_mpc(t, origin.parent_path());
    if (enabled(t)) cfg.walking_mpc = s;
  }
  if (const toml::node* i = root.get("impact_mpc")) {
    if (!i->is_table()) top.fail("impact_mpc", "must be an [impact_mpc] table");
    const Table t(*i->as_table(), "impact_mpc", file);
    const ImpactMpcSchedule s = parse_impact_mpc(t);
    if (enabled(t)) cfg.impact_mpc = s;
  }
  std::optional<Table> locomotion_table;
  if (const toml::node* l = root.get("locomotion")) {
    if (!l->is_table()) top.fail("locomotion", "must be a [locomotion] table");
    locomotion_table.emplace(*l->as_table(), "locomotion", file);
    const LocomotionSchedule s = parse_locomotion(*locomotion_table, origin.parent_path());
    if (enabled(*locomotion_table)) cfg.locomotion = s;
  }
  const auto buses = array_of_tables(root, "bus", file);
  if (buses.empty()) top.fail("bus", "no [[bus]] declared");
  for (std::size_t i = 0; i < buses.size(); ++i) {
    const Table t(*buses[i], "bus[" + std::to_string(i) + "]", file);
    t.only({"name", "interface", "sim_interface", "fd"});
    BusConfig b{t.get<std::string>("name"), t.get<std::string>("interface"),
                t.get_or<std::string>("sim_interface", ""), t.get_or<bool>("fd", true)};
    if (sim && !b.sim_interface.empty()) b.interface = b.sim_interface;
    if (cfg.bus(b.name) != nullptr) t.fail("name", "'" + b.name + "' declared twice");
    cfg.buses.push_back(b);
  }
  const auto nodes = array_of_tables(root, "node", file);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    NodeConfig n = parse_node(Table(*nodes[i], "node[" + std::to_string(i) + "]", file), cfg);
    for (const NodeConfig& other : cfg.nodes) {
      if (other.bus == n.bus && other.id == n.id) {
        throw ConfigError(file + ": node[" + std::to_string(i) + "].id: " + std::to_string(n.id) +
                          " is already used on bus " + n.bus);
      }
      if (!n.joint.empty() && other.joint == n.joint) {
        throw ConfigError(file + ": node[" + std::to_string(i) + "].joint: '" + n.joint +
                          "' twice");
      }
    }
    cfg.nodes.push_back(n);
  }
  if (cfg.locomotion) {  // its joints and trunk IMU bus must be configured
    const Table& t = *locomotion_table;
    for (std::size_t i = 0; i < cfg.locomotion->joints.size(); ++i) {
      const std::string& name = cfg.locomotion->joints[i];
      const bool known = std::any_of(cfg.nodes.begin(), cfg.nodes.end(), [&](const NodeConfig& n) {
        return n.kind == NodeKind::kMotorDriver && n.joint == name;
      });
      if (!known) t.fail("joints[" + std::to_string(i) + "]", "'" + name + "' is no motor driver's joint");
    }
    if (cfg.bus(cfg.locomotion->trunk_imu_bus) == nullptr) {
      t.fail("trunk_imu_bus", "'" + cfg.locomotion->trunk_imu_bus + "' is not a declared [[bus]]");
    }
  }
  return cfg;
}

PlantardConfig load_config(const std::filesystem::path& path, bool sim) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  PlantardConfig cfg = parse_config(text.str(), path, sim);
  if (cfg.softfoot) {
    try {
      cfg.softfoot->foot = softfoot::load_softfoot_config(cfg.softfoot->model);
    } catch (const softfoot::ModelConfigError& e) {
      throw ConfigError(path.string() + ": softfoot.model: " + e.what());
    }
  }
  if (cfg.sole) {
    try {
      cfg.sole->loaded = plantar::sole::load_sole_config(cfg.sole->config.string());
      if (cfg.sole->material.empty()) cfg.sole->material = cfg.sole->loaded->default_material;
      cfg.sole->loaded->material(cfg.sole->material);  // throws for an unknown one
    } catch (const plantar::sole::SoleError& e) {
      throw ConfigError(path.string() + ": sole: " + e.what());
    }
  }
  if (cfg.walking_mpc) {
    try {
      cfg.walking_mpc->loaded = gait::load_gait_file(cfg.walking_mpc->gait.string());
      if (cfg.walking_mpc->knots > 0) cfg.walking_mpc->loaded->mpc.knots = cfg.walking_mpc->knots;
    } catch (const gait::GaitError& e) {
      throw ConfigError(path.string() + ": walking_mpc.gait: " + e.what());
    }
  }
  if (cfg.locomotion) {
    try {
      cfg.locomotion->loaded = gait::load_gait_file(cfg.locomotion->gait.string());
    } catch (const gait::GaitError& e) {
      throw ConfigError(path.string() + ": locomotion.gait: " + e.what());
    }
  }
  return cfg;
}

}  // namespace plantar::plantard
