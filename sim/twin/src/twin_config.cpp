#include "plantar/sim/twin/twin_config.hpp"

#include <filesystem>

#include "plantar/sim/pmsm_joint_params.hpp"
#include "plantar/sim/toml_reader.hpp"

namespace plantar::sim::twin {
namespace {

std::string sibling(const std::string& toml_path, const std::string& name) {
  const std::filesystem::path p(name);
  if (p.is_absolute()) {
    return p.string();
  }
  return (std::filesystem::path(toml_path).parent_path() / p).lexically_normal().string();
}

void load_gait_values(const std::string& path, TwinConfig& c) {
  const toml::table root = parse_config_file(path);
  const TableReader r(root, path);
  c.contact.friction = r.positive("robot.friction_coefficient");
  c.gravity_mps2 = r.positive("robot.gravity_mps2");
  c.expected_mass_kg = r.positive("robot.mass_kg");
}

void load_contact(const TableReader& r, ContactParams& c) {
  c.solref_timeconst_s = r.positive("contact.solref_timeconst_s");
  c.solref_dampratio = r.positive("contact.solref_dampratio");
  c.solimp = r.numbers<3>("contact.solimp");
  if (!(c.solimp[0] > 0 && c.solimp[0] <= c.solimp[1] && c.solimp[1] < 1 && c.solimp[2] > 0)) {
    r.fail("contact.solimp", "must be [dmin, dmax, width] with 0 < dmin <= dmax < 1, width > 0");
  }
  c.corner_sphere_radius_m = r.positive("contact.corner_sphere_radius_m");
  c.condim = r.positive_integer("contact.condim");
  if (c.condim != 1 && c.condim != 3 && c.condim != 4 && c.condim != 6) {
    r.fail("contact.condim", "must be 1, 3, 4 or 6 (MuJoCo)");
  }
}

}  // namespace

TwinConfig load_twin_config(const std::string& toml_path) {
  try {
    const toml::table root = parse_config_file(toml_path);
    const TableReader r(root, toml_path);
    TwinConfig c;
    c.model_path = sibling(toml_path, r.text("model.urdf"));
    c.timestep_s = r.positive("sim.timestep_s");
    const std::string integrator = r.text("sim.integrator");
    if (integrator == "euler") {
      c.integrator = Integrator::kEuler;
    } else if (integrator == "implicit") {
      c.integrator = Integrator::kImplicit;
    } else {
      r.fail("sim.integrator", "must be \"euler\" or \"implicit\"");
    }
    c.seed = static_cast<std::uint32_t>(r.positive_integer("sim.seed"));
    load_contact(r, c.contact);
    c.joint_damping = r.boolean("joints.damping");
    c.joint_coulomb = r.boolean("joints.coulomb");
    load_gait_values(sibling(toml_path, r.text("model.gait_config")), c);
    const PmsmJointParams joint =
        load_pmsm_joint_params(sibling(toml_path, r.text("model.joint_config")));
    c.gear_ratio = joint.gear_ratio;
    c.rotor_inertia_kgm2 = joint.motor.rotor_inertia_kgm2;
    c.viscous_Nms_per_rad = joint.load.viscous_Nms_per_rad;
    c.coulomb_Nm = joint.load.coulomb_Nm;
    c.imu = load_imu_sensor_params(sibling(toml_path, r.text("model.imu_config")));
    return c;
  } catch (const ConfigError& e) {
    throw TwinError(e.what());
  }
}

Leg4Geometry<double> load_gait_leg_geometry(const std::string& gait_toml, double* com_height_m) {
  try {
    const toml::table root = parse_config_file(gait_toml);
    const TableReader r(root, gait_toml);
    Leg4Geometry<double> g;
    g.hip_height_m = r.positive("robot.hip_height_m");
    g.hip_width_m = r.positive("robot.hip_width_m");
    g.l1_m = r.positive("robot.l1_m");
    g.l2_m = r.positive("robot.l2_m");
    g.l3_m = r.positive("robot.l3_m");
    if (com_height_m != nullptr) {
      *com_height_m = r.positive("robot.com_height_m");
    }
    return g;
  } catch (const ConfigError& e) {
    throw TwinError(e.what());
  }
}

std::string default_gait_config_path() {
  return std::string(PLANTAR_CONFIG_DIR) + "/gait.toml";
}

std::string default_twin_config_path() {
  return std::string(PLANTAR_CONFIG_DIR) + "/twin.toml";
}

}  // namespace plantar::sim::twin
