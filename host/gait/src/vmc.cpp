#include "plantar/gait/vmc.hpp"

#include <Eigen/Cholesky>

namespace plantar::gait {

Vmc::Vmc(const VmcParams& params, const RobotParams& robot) : params_(params), robot_(robot) {
  if (!params.kp_pos_per_s2.allFinite() || !params.kd_pos_per_s.allFinite() ||
      !params.kp_rot_Nm_per_rad.allFinite() || !params.kd_rot_Nms_per_rad.allFinite()) {
    throw GaitError("Vmc: non-finite gains");
  }
}

std::array<AnkleWrench<double>, 2> Vmc::wrenches(const SrbState<double>& x, const ComReference& ref,
                                                 const std::array<MpcFoot, 2>& feet) const {
  std::array<AnkleWrench<double>, 2> out{};
  const Eigen::Vector3d p = x.segment<3>(srb::kPos);
  const Eigen::Vector3d v = x.segment<3>(srb::kVel);
  const Eigen::Vector3d theta = x.segment<3>(srb::kTheta);
  const Eigen::Vector3d omega = x.segment<3>(srb::kOmega);
  Eigen::Matrix<double, 6, 1> wanted;
  wanted.head<3>() = robot_.mass_kg * (ref.acceleration_mps2 +
                                       params_.kp_pos_per_s2.cwiseProduct(ref.position_m - p) +
                                       params_.kd_pos_per_s.cwiseProduct(ref.velocity_mps - v) +
                                       Eigen::Vector3d(0, 0, robot_.gravity_mps2));
  wanted.tail<3>() = -params_.kp_rot_Nm_per_rad.cwiseProduct(theta) -
                     params_.kd_rot_Nms_per_rad.cwiseProduct(omega);
  Eigen::Matrix<double, 6, 8> g = Eigen::Matrix<double, 6, 8>::Zero();
  int cols = 0;
  std::array<int, 2> col{-1, -1};
  for (std::size_t s = 0; s < 2; ++s) {
    if (!feet[s].stance) {
      continue;
    }
    col[s] = cols;
    g.block<3, 3>(0, cols).setIdentity();
    g.block<3, 3>(3, cols) = skew(Eigen::Vector3d(feet[s].position_m - p));
    g.block<3, 1>(3, cols + 3) = feet[s].ankle_axis_world;
    cols += 4;
  }
  if (cols == 0) {
    return out;
  }
  // Minimum-norm least squares: (G^T G + eps I) u = G^T w (eps only regularises).
  const Eigen::MatrixXd gs = g.leftCols(cols);
  const Eigen::MatrixXd normal = gs.transpose() * gs + 1e-6 * Eigen::MatrixXd::Identity(cols, cols);
  const Eigen::VectorXd u = normal.ldlt().solve(gs.transpose() * wanted);
  for (std::size_t s = 0; s < 2; ++s) {
    if (col[s] >= 0 && u.allFinite()) {
      out[s].force_N = u.segment<3>(col[s]);
      out[s].ankle_moment_Nm = u(col[s] + 3);
    }
  }
  return out;
}

}  // namespace plantar::gait
