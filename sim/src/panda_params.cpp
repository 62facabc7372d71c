#include "plantar/sim/panda_params.hpp"

#include <Eigen/Eigenvalues>

#include "plantar/sim/toml_reader.hpp"

namespace plantar::sim {

namespace {

constexpr std::size_t kJoints = kPandaJoints;

PandaVector to_vector(const std::array<double, kJoints>& a) {
  return Eigen::Map<const PandaVector>(a.data());
}

void require_positive(const PandaVector& v, const std::string& path, const char* key) {
  if (!(v.minCoeff() > 0.0)) {
    throw ConfigError(path + ": key '" + key + "' must hold positive numbers only");
  }
}

// A physical rigid body: principal moments positive and each at most the sum of the others.
bool physical_inertia(const Eigen::Matrix3d& inertia) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  const Eigen::Vector3d m = eig.eigenvalues();
  return m.minCoeff() > 0.0 && m(0) <= m(1) + m(2) && m(1) <= m(0) + m(2) && m(2) <= m(0) + m(1);
}

void read_inertia(const TableReader& r, const std::string& path, PandaParams& p) {
  const auto mass = r.numbers<kJoints>("inertia.mass_kg");
  const auto cx = r.numbers<kJoints>("inertia.com_x_m");
  const auto cy = r.numbers<kJoints>("inertia.com_y_m");
  const auto cz = r.numbers<kJoints>("inertia.com_z_m");
  const auto ixx = r.numbers<kJoints>("inertia.ixx_kgm2");
  const auto iyy = r.numbers<kJoints>("inertia.iyy_kgm2");
  const auto izz = r.numbers<kJoints>("inertia.izz_kgm2");
  const auto ixy = r.numbers<kJoints>("inertia.ixy_kgm2");
  const auto ixz = r.numbers<kJoints>("inertia.ixz_kgm2");
  const auto iyz = r.numbers<kJoints>("inertia.iyz_kgm2");
  for (std::size_t i = 0; i < kJoints; ++i) {
    LinkInertia<double>& l = p.links[i];
    l.mass_kg = mass[i];
    l.com_m = {cx[i], cy[i], cz[i]};
    l.inertia_kgm2 << ixx[i], ixy[i], ixz[i], ixy[i], iyy[i], iyz[i], ixz[i], iyz[i], izz[i];
    if (!(l.mass_kg > 0.0) || !physical_inertia(l.inertia_kgm2)) {
      throw ConfigError(path + ": link " + std::to_string(i + 1) +
                        ": mass must be > 0 and the inertia tensor physical");
    }
  }
  p.gravity_mps2 = r.non_negative("inertia.gravity_mps2");
}

void read_limits(const TableReader& r, const std::string& path, PandaParams& p) {
  PandaLimits& l = p.limits;
  l.q_min_rad = to_vector(r.numbers<kJoints>("limits.q_min_rad"));
  l.q_max_rad = to_vector(r.numbers<kJoints>("limits.q_max_rad"));
  l.qd_max_rad_s = to_vector(r.numbers<kJoints>("limits.qdot_max_rad_s"));
  l.qdd_max_rad_s2 = to_vector(r.numbers<kJoints>("limits.qddot_max_rad_s2"));
  l.tau_max_Nm = to_vector(r.numbers<kJoints>("limits.tau_max_Nm"));
  require_positive(l.qd_max_rad_s, path, "limits.qdot_max_rad_s");
  require_positive(l.qdd_max_rad_s2, path, "limits.qddot_max_rad_s2");
  require_positive(l.tau_max_Nm, path, "limits.tau_max_Nm");
  require_positive(l.q_max_rad - l.q_min_rad, path, "limits.q_max_rad - limits.q_min_rad");
}

}  // namespace

PandaDynamics PandaParams::dynamics() const {
  Pose3<double> tool = Pose3<double>::Identity();
  tool.translation() = Eigen::Vector3d(0.0, 0.0, tool_d_m);
  const DhChain<double, kPandaJoints> chain(dh, DhConvention::kModified, Pose3<double>::Identity(),
                                            tool);
  return PandaDynamics(chain, links, Eigen::Vector3d(0.0, 0.0, -gravity_mps2));
}

PandaParams load_panda_params(const std::string& path) {
  const toml::table root = parse_config_file(path);
  const TableReader r(root, path);
  PandaParams p;
  const auto a = r.numbers<kJoints>("kinematics.a_m");
  const auto d = r.numbers<kJoints>("kinematics.d_m");
  const auto alpha = r.numbers<kJoints>("kinematics.alpha_rad");
  for (std::size_t i = 0; i < kJoints; ++i) {
    p.dh[i] = DhLink<double>{a[i], alpha[i], d[i], 0.0, JointType::kRevolute};
  }
  p.tool_d_m = r.non_negative("kinematics.tool_d_m");
  read_inertia(r, path, p);
  read_limits(r, path, p);
  return p;
}

std::string default_panda_config_path() {
  return PLANTAR_CONFIG_DIR "/panda.toml";
}

}  // namespace plantar::sim
