// The twin's configuration: config/twin.toml plus the values it takes from the files that own
// them (joint_m107.toml: gear, rotor inertia, friction; gait.toml: ground friction, gravity,
// total mass; imu_mpu9250.toml: the trunk IMU's noise). Every key required; a bad one is a
// TwinError naming the file and the key.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "plantar/common/leg4.hpp"
#include "plantar/sim/mpu9250_model.hpp"  // ImuSensorParams

namespace plantar::sim::twin {

// Every twin failure: the message names the component (file/element, or "twin" and the time)
// and the reason.
class TwinError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ContactParams {
  double solref_timeconst_s = 0.005;
  double solref_dampratio = 1.0;
  std::array<double, 3> solimp{0.9, 0.95, 0.001};
  double corner_sphere_radius_m = 0.005;
  int condim = 3;
  double friction = 0.6;  // gait.toml [robot] friction_coefficient
};

enum class Integrator { kEuler, kImplicit };

struct TwinConfig {
  std::string model_path;  // biped.urdf (absolute)
  double timestep_s = 0.0005;
  Integrator integrator = Integrator::kImplicit;
  std::uint32_t seed = 1;
  ContactParams contact;
  double gravity_mps2 = 9.81;
  double expected_mass_kg = 40.0;  // gait.toml mass_kg: the URDF must agree
  // Joint modules (joint_m107.toml), output side.
  double gear_ratio = 36.0;
  double rotor_inertia_kgm2 = 1.5e-4;
  double viscous_Nms_per_rad = 0.8;
  double coulomb_Nm = 4.0;
  bool joint_damping = true;
  bool joint_coulomb = true;
  ImuSensorParams imu;
  double armature_kgm2() const { return rotor_inertia_kgm2 * gear_ratio * gear_ratio; }
};

TwinConfig load_twin_config(const std::string& toml_path);
std::string default_twin_config_path();  // the repository's config/twin.toml

// The host's leg geometry from gait.toml [robot] (hip height/width, l1..l3) and its COM height
// (the height of B in the host's stance): what the host's leg4/biped are built from.
Leg4Geometry<double> load_gait_leg_geometry(const std::string& gait_toml,
                                            double* com_height_m = nullptr);
std::string default_gait_config_path();

}  // namespace plantar::sim::twin
