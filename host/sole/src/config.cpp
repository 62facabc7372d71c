#include "plantar/sole/config.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <string_view>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/mesh_io.hpp"

namespace plantar::sole {
namespace {

// Typed access to the keys of one parsed file; every failure names the file and the key.
class Keys {
 public:
  Keys(const toml::table& root, std::string file) : root_(root), file_(std::move(file)) {}

  [[noreturn]] void fail(std::string_view key, std::string_view what) const {
    throw ConfigError(file_ + ": key '" + std::string(key) + "' " + std::string(what));
  }

  toml::node_view<const toml::node> at(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    return node;
  }

  double real(std::string_view key) const {
    const auto v = at(key).value<double>();
    if (!v || !std::isfinite(*v)) {
      fail(key, "must be a finite number");
    }
    return *v;
  }

  double positive(std::string_view key) const {
    const double v = real(key);
    if (!(v > 0)) {
      fail(key, "must be > 0");
    }
    return v;
  }

  bool boolean(std::string_view key) const {
    const auto v = at(key).value<bool>();
    if (!v) {
      fail(key, "must be true or false");
    }
    return *v;
  }

  std::string text(std::string_view key) const {
    const auto v = at(key).value<std::string>();
    if (!v) {
      fail(key, "must be a string");
    }
    return *v;
  }

  // One of `choices` (listed in the message when it is not).
  std::string choice(std::string_view key, std::initializer_list<std::string_view> choices) const {
    std::string v = text(key);
    std::string list;
    for (const auto c : choices) {
      if (v == c) {
        return v;
      }
      list += (list.empty() ? "\"" : ", \"") + std::string(c) + "\"";
    }
    fail(key, "must be one of " + list + ", not \"" + v + "\"");
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(std::string_view key) const {
    const toml::array* a = at(key).as_array();
    if (a == nullptr || a->size() != N) {
      fail(key, "must be an array of " + std::to_string(N));
    }
    Eigen::Matrix<double, N, 1> out;
    for (int k = 0; k < N; ++k) {
      const auto v = (*a)[static_cast<std::size_t>(k)].value<double>();
      if (!v || !std::isfinite(*v)) {
        fail(key, "must hold finite numbers");
      }
      out(k) = *v;
    }
    return out;
  }

  int integer(std::string_view key, int lo, int hi) const {
    const auto v = at(key).value<std::int64_t>();
    if (!v || *v < lo || *v > hi) {
      fail(key, "must be an integer " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return static_cast<int>(*v);
  }

  std::array<int, 3> counts(std::string_view key) const {
    const Eigen::Vector3d v = vector<3>(key);
    std::array<int, 3> out{};
    for (int k = 0; k < 3; ++k) {
      if (v(k) != std::floor(v(k)) || v(k) < 1 || v(k) > 1000) {
        fail(key, "must hold integers 1..1000");
      }
      out[static_cast<std::size_t>(k)] = static_cast<int>(v(k));
    }
    return out;
  }

  const toml::table& table(std::string_view key) const {
    const toml::table* t = at(key).as_table();
    if (t == nullptr) {
      fail(key, "must be a table");
    }
    return *t;
  }

  const std::string& file() const { return file_; }

 private:
  const toml::table& root_;
  std::string file_;
};

// "file:line:column: what" for a file toml++ cannot parse.
toml::table parse_toml(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw ConfigError(path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                      ": " + std::string(e.description()));
  }
}

SoleMaterial read_material(const Keys& k, const std::string& name) {
  const std::string p = "materials." + name + ".";
  SoleMaterial m;
  m.name = name;
  m.elastic.young_modulus_Pa = k.real(p + "young_modulus_Pa");
  m.elastic.poisson_ratio = k.real(p + "poisson_ratio");
  try {
    validate(m.elastic);
  } catch (const MaterialError& e) {
    k.fail(p + "young_modulus_Pa/poisson_ratio", e.what());
  }
  m.friction_coefficient = k.positive(p + "friction_coefficient");
  m.element = k.choice(p + "element", {"tet4", "tet10"}) == "tet4" ? ElementOrder::kLinear
                                                                   : ElementOrder::kQuadratic;
  return m;
}

void read_mesh(const Keys& k, SoleConfig& c) {
  const std::string source = k.text("mesh.source");
  if (source != "box") {
    c.mesh_file = std::filesystem::path(source).is_absolute() ? std::filesystem::path(source)
                                                              : c.file.parent_path() / source;
  }
  const Eigen::Vector3d size = k.vector<3>("mesh.box_size_m");
  if (!(size.minCoeff() > 0)) {
    k.fail("mesh.box_size_m", "must be > 0");
  }
  const auto cells = k.counts("mesh.box_cells");
  c.box = {size.x(), size.y(), size.z(), cells[0], cells[1], cells[2]};
}

void read_cache(const Keys& k, SoleConfig& c) {
  if (!k.boolean("cache.enabled")) {
    return;
  }
  const std::string dir = k.text("cache.dir");
  c.cache_dir = dir.empty() ? default_cache_dir() : std::filesystem::path(dir);
  try {
    check_cache_dir(c.cache_dir);
  } catch (const ConfigError& e) {
    k.fail("cache.dir", e.what());
  }
}

ContactOptions read_contact(const Keys& k) {
  ContactOptions c;
  c.relative_tolerance = k.positive("contact.relative_tolerance");
  c.max_sweeps = k.integer("contact.max_sweeps", 1, 1'000'000);
  c.max_local_iterations = k.integer("contact.max_local_iterations", 1, 10'000);
  c.active_set_iterations = k.integer("contact.active_set_iterations", 0, 1000);
  return c;
}

PoseOptions read_pose(const Keys& k) {
  PoseOptions p;
  p.force_tolerance_rel = k.positive("pose.force_tolerance_rel");
  p.zmp_tolerance_m = k.positive("pose.zmp_tolerance_m");
  p.torque_tolerance_Nm = k.positive("pose.torque_tolerance_Nm");
  p.max_iterations = k.integer("pose.max_iterations", 1, 10'000);
  p.loose_contact_tolerance = k.positive("pose.loose_contact_tolerance");
  p.jacobian_contact_tolerance = k.positive("pose.jacobian_contact_tolerance");
  p.fd_step_m = k.positive("pose.fd_step_m");
  p.fd_step_rad = k.positive("pose.fd_step_rad");
  p.max_compression_ratio = k.positive("pose.max_compression_ratio");
  p.friction_margin = k.real("pose.friction_margin");
  if (!(p.friction_margin >= 0 && p.friction_margin < 1)) {
    k.fail("pose.friction_margin", "must lie in [0, 1)");
  }
  p.zmp_margin_m = k.real("pose.zmp_margin_m");
  if (p.max_compression_ratio >= 1) {
    k.fail("pose.max_compression_ratio", "must be < 1");
  }
  return p;
}

WalkParams read_walk(const Keys& k) {
  WalkParams w;
  w.body_mass_kg = k.positive("walk.body_mass_kg");
  w.steps = k.integer("walk.steps", 1, 1000);
  w.step_length_m = k.real("walk.step_length_m");
  w.step_width_m = k.real("walk.step_width_m");
  w.step_period_s = k.positive("walk.step_period_s");
  w.double_support_s = k.positive("walk.double_support_s");
  w.zmp_heel_m = k.real("walk.zmp_heel_m");
  w.zmp_toe_m = k.real("walk.zmp_toe_m");
  w.fore_aft_force_ratio = k.real("walk.fore_aft_force_ratio");
  w.min_force_ratio = k.positive("walk.min_force_ratio");
  w.swing_clearance_m = k.real("walk.swing_clearance_m");
  w.sample_period_s = k.positive("walk.sample_period_s");
  try {
    HeelToToeWalk check(w);
  } catch (const SoleError& e) {
    k.fail("walk", e.what());
  }
  return w;
}

}  // namespace

const SoleMaterial& SoleConfig::material(const std::string& name) const {
  const auto it = materials.find(name);
  if (it == materials.end()) {
    throw ConfigError(file.string() + ": no material '" + name + "' under [materials]");
  }
  return it->second;
}

SoleConfig load_sole_config(const std::string& path) {
  const toml::table root = parse_toml(path);
  const Keys k(root, path);
  SoleConfig c;
  c.file = path;
  read_mesh(k, c);
  c.ankle_in_sole_m = k.vector<3>("foot.ankle_position_m");
  for (const auto& [name, value] : k.table("materials")) {
    (void)value;
    const std::string n(name.str());
    c.materials.emplace(n, read_material(k, n));
  }
  c.default_material = k.text("sole.material");
  if (c.materials.count(c.default_material) == 0) {
    k.fail("sole.material", "names no table under [materials]");
  }
  c.sparse_solver = k.choice("fem.sparse_solver", {"cholmod", "eigen"}) == "cholmod"
                        ? SparseSolverKind::kCholmod
                        : SparseSolverKind::kEigenSimplicial;
  if (c.sparse_solver == SparseSolverKind::kCholmod && !cholmod_available()) {
    k.fail("fem.sparse_solver", "is \"cholmod\" but this build has no libcholmod");
  }
  c.max_condition = k.positive("fem.max_condition");
  read_cache(k, c);
  c.contact = read_contact(k);
  c.pose = read_pose(k);
  c.walk = read_walk(k);
  return c;
}

std::string default_sole_config_path() {
  return PLANTAR_CONFIG_DIR "/sole.toml";
}

TetMesh build_mesh(const SoleConfig& c, ElementOrder order) {
  TetMesh mesh = c.mesh_file.empty() ? make_box_mesh(c.box) : read_mesh(c.mesh_file.string());
  if (mesh.order != order) {
    if (mesh.order == ElementOrder::kQuadratic) {
      throw ConfigError(c.file.string() + ": the mesh file " + c.mesh_file.string() +
                        " has tet10 elements but a material asks for tet4");
    }
    mesh = to_quadratic(mesh);
  }
  validate(mesh);
  return mesh;
}

CondensedSole condense(const SoleConfig& c, const std::string& name, CacheReport* report) {
  const SoleMaterial& m = c.material(name);
  return load_or_compute(build_mesh(c, m.element), m.elastic, c.cache_dir, report, c.sparse_solver,
                         c.max_condition);
}

}  // namespace plantar::sole
