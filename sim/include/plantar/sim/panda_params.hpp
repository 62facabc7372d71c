// Franka Emika Panda model parameters (D-H, Gaz et al. 2019 inertial parameters, limits),
// loaded from config/panda.toml, the one file that holds them.
#pragma once

#include <array>
#include <string>

#include "plantar/common/rigid_body.hpp"
#include "plantar/sim/config_error.hpp"

namespace plantar::sim {

inline constexpr int kPandaJoints = 7;

using PandaVector = Eigen::Matrix<double, kPandaJoints, 1>;
using PandaDynamics = SerialArmDynamics<double, kPandaJoints>;
using PandaLimits = JointLimits<double, kPandaJoints>;

struct PandaParams {
  std::array<DhLink<double>, kPandaJoints> dh{};  // modified (Craig) rows
  double tool_d_m = 0;                            // tool point along z_7
  std::array<LinkInertia<double>, kPandaJoints> links{};
  double gravity_mps2 = 0;  // along -z of the base
  PandaLimits limits;

  PandaDynamics dynamics() const;
};

// Franka's "ready" configuration: the tool 0.59 m above the base, 0.31 m in front of it,
// pointing straight down.
inline PandaVector panda_ready_pose() {
  PandaVector q;
  q << 0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398;
  return q;
}

// Reads and validates every key (ConfigError names the file and the key). Masses must be
// positive, inertia tensors positive definite and satisfy the triangle inequality, limits
// positive and q_min < q_max.
PandaParams load_panda_params(const std::string& path);

// The repository's default file (config/panda.toml), located at build time.
std::string default_panda_config_path();

}  // namespace plantar::sim
