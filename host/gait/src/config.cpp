#include "plantar/gait/config.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string_view>

namespace plantar::gait {
namespace {

enum class Sign { kPositive, kNonNegative };

// One number of the file and where it goes.
struct Key {
  const char* name;  // dotted: "table.key"
  double* value;
  Sign sign;
};

class Reader {
 public:
  Reader(const toml::table& root, std::string file) : root_(root), file_(std::move(file)) {}

  double number(std::string_view key, Sign sign) const {
    const auto v = node(key).value<double>();  // integers convert too
    if (!v || !std::isfinite(*v)) fail(key, "must be a finite number");
    if (sign == Sign::kPositive && !(*v > 0.0)) fail(key, "must be > 0");
    if (sign == Sign::kNonNegative && !(*v >= 0.0)) fail(key, "must be >= 0");
    return *v;
  }
  void numbers(std::initializer_list<Key> keys) const {
    for (const Key& k : keys) *k.value = number(k.name, k.sign);
  }
  int positive_integer(std::string_view key) const {
    const toml::node_view<const toml::node> n = node(key);
    const auto v = n.value<std::int64_t>();
    if (!n.is_integer() || !v || *v <= 0 || *v > 1'000'000) {
      fail(key, "must be a positive integer");
    }
    return static_cast<int>(*v);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(std::string_view key, Sign sign) const {
    const toml::array* a = node(key).as_array();
    if (a == nullptr || a->size() != static_cast<std::size_t>(N)) {
      fail(key, "must be an array of " + std::to_string(N) + " elements");
    }
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      const auto v = (*a)[static_cast<std::size_t>(i)].value<double>();
      if (!v || !std::isfinite(*v)) fail(key, "must hold finite numbers only");
      out(i) = *v;
    }
    if (sign == Sign::kPositive && !(out.minCoeff() > 0)) fail(key, "must be > 0");
    if (sign == Sign::kNonNegative && !(out.minCoeff() >= 0)) fail(key, "must be >= 0");
    return out;
  }
  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    throw GaitError(file_ + ": key '" + std::string(key) + "' " + what);
  }

 private:
  toml::node_view<const toml::node> node(std::string_view key) const {
    const toml::node_view<const toml::node> n = root_.at_path(key);
    if (!n) fail(key, "is missing");
    return n;
  }

  const toml::table& root_;
  std::string file_;
};

constexpr Sign kPos = Sign::kPositive;
constexpr Sign kNonNeg = Sign::kNonNegative;

RobotParams read_robot(const Reader& r) {
  RobotParams rb;
  rb.inertia_diag_kgm2 = r.vector<3>("robot.inertia_diag_kgm2", kPos);
  r.numbers({{"robot.mass_kg", &rb.mass_kg, kPos},
             {"robot.hip_height_m", &rb.leg.hip_height_m, kPos},
             {"robot.hip_width_m", &rb.leg.hip_width_m, kPos},
             {"robot.l1_m", &rb.leg.l1_m, kPos},
             {"robot.l2_m", &rb.leg.l2_m, kPos},
             {"robot.l3_m", &rb.leg.l3_m, kPos},
             {"robot.com_height_m", &rb.com_height_m, kPos},
             {"robot.foot_heel_m", &rb.foot_heel_m, kNonNeg},
             {"robot.foot_toe_m", &rb.foot_toe_m, kNonNeg},
             {"robot.friction_coefficient", &rb.friction_coefficient, kPos},
             {"robot.gravity_mps2", &rb.gravity_mps2, kPos},
             {"robot.joint_armature_kgm2", &rb.joint_armature_kgm2, kPos}});
  return rb;
}

GaitParams read_gait(const Reader& r) {
  GaitParams g;
  g.steps = r.positive_integer("gait.steps");
  r.numbers({{"gait.step_length_m", &g.step_length_m, kNonNeg},
             {"gait.step_width_m", &g.step_width_m, kPos},
             {"gait.step_height_m", &g.step_height_m, kPos},
             {"gait.single_support_s", &g.single_support_s, kPos},
             {"gait.double_support_s", &g.double_support_s, kPos},
             {"gait.initial_double_support_s", &g.initial_double_support_s, kPos},
             {"gait.final_double_support_s", &g.final_double_support_s, kPos},
             {"gait.swing_end_depth_m", &g.swing_end_depth_m, kNonNeg}});
  return g;
}

MpcParams read_mpc(const Reader& r) {
  MpcParams m;
  m.knots = r.positive_integer("mpc.knots");
  m.state_weights = r.vector<12>("mpc.state_weights", kNonNeg);
  r.numbers({{"mpc.horizon_s", &m.horizon_s, kPos},
             {"mpc.force_weight_per_N2", &m.force_weight_per_N2, kPos},
             {"mpc.moment_weight_per_N2m2", &m.moment_weight_per_N2m2, kPos},
             {"mpc.fz_min_N", &m.fz_min_N, kNonNeg},
             {"mpc.fz_max_N", &m.fz_max_N, kPos},
             {"mpc.friction_coefficient", &m.friction_coefficient, kPos},
             {"mpc.tilt_limit_deg", &m.tilt_limit_deg, kNonNeg}});
  if (!(m.fz_max_N > m.fz_min_N)) r.fail("mpc.fz_max_N", "must be > mpc.fz_min_N");
  m.max_iterations = static_cast<int>(r.number("mpc.max_iterations", kNonNeg));
  return m;
}

SwingPdParams read_swing(const Reader& r) {
  SwingPdParams w;
  w.kp_N_per_m = r.vector<3>("swing.kp_N_per_m", kNonNeg);
  w.kd_Ns_per_m = r.vector<3>("swing.kd_Ns_per_m", kNonNeg);
  r.numbers({{"swing.ankle_kp_Nm_per_rad", &w.ankle_kp_Nm_per_rad, kNonNeg},
             {"swing.ankle_kd_Nms_per_rad", &w.ankle_kd_Nms_per_rad, kNonNeg}});
  return w;
}

VmcParams read_vmc(const Reader& r) {
  VmcParams v;
  v.kp_pos_per_s2 = r.vector<3>("vmc.kp_pos_per_s2", kNonNeg);
  v.kd_pos_per_s = r.vector<3>("vmc.kd_pos_per_s", kNonNeg);
  v.kp_rot_Nm_per_rad = r.vector<3>("vmc.kp_rot_Nm_per_rad", kNonNeg);
  v.kd_rot_Nms_per_rad = r.vector<3>("vmc.kd_rot_Nms_per_rad", kNonNeg);
  return v;
}

}  // namespace

GaitFile load_gait_file(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw GaitError(path + ": " + std::string(e.description()) + " at line " +
                    std::to_string(e.source().begin.line));
  }
  const Reader r(root, path);
  GaitFile f;
  f.robot = read_robot(r);
  f.gait = read_gait(r);
  f.mpc = read_mpc(r);
  f.swing = read_swing(r);
  f.vmc = read_vmc(r);
  f.control_period_s = r.number("mpc.control_period_s", kPos);
  return f;
}

}  // namespace plantar::gait
