// Walking pattern generator of seed 000 §II (eq. 1): for the footsteps and timeline of a
// GaitPlan, the ZMP of every foot in contact as 5th-order polynomials over its single- and
// double-support phases, minimising
//   c = int lambda |F_COM|^2 + (1 - lambda) |Gamma_a|^2 dt + epsilon int_DSP |A_1|^2 + |A_2|^2 dt
// with the LIPM (the seed's "simple pendulum"): F_COM = m g/z_c (c - z) the horizontal COM force
// [N], z = sum_i sigma_i z_i the global ZMP, Gamma_a = sigma_i m g (z_i - a_i) the ankle torque of
// foot i [N m] (a_i its ankle), A_i = z_i'' the acceleration of its ZMP in double support
// [m/s^2]. SI units as printed; lambda = 0.6, epsilon = 15 (seed §V).
//
// What the seed leaves to its reference [8], chosen here:
//  * the load share sigma_i of each foot is prescribed: 1 in single support, a quintic
//    smoothstep 0 -> 1 for the landing foot over double support (zero force and force rate at
//    touch-down and lift-off); the initial and final double supports share from/to 1/2;
//  * the two horizontal axes are independent problems (the LIPM, the cost and the bounds
//    separate), each a QP (host/qp) over the polynomial coefficients with: C^2 continuity of
//    every foot's ZMP across its phases, the COM starting and ending at rest between the feet,
//    and each foot's ZMP inside its sole (x in [-heel, toe] about the ankle, y within the half
//    width) at every sample. The COM follows the exact discrete LIPM over sample_period_s.
// The heel-to-toe motion is not imposed: it comes out of lambda (the COM force pulls the ZMP
// after the COM, which passes over the foot) against the ankle torque.
//
// Output per foot (the input of the sole estimator, host/sole): F^d = sigma_i (m g/z_c (c - z),
// m g) and Z^d = z_i (world), nullopt while the foot is in the air.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "plantar/gait/params.hpp"
#include "plantar/gait/plan.hpp"

namespace plantar::gait {

struct FootTarget {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // F^d, ground on foot, world
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();    // Z^d, world ground plane
  double share = 0;                                   // sigma_i
};

struct WpgReport {
  std::array<double, 2> cost{0, 0};  // x, y axis: value of eq. 1's integral
  std::array<int, 2> qp_iterations{0, 0};
  int variables_per_axis = 0;
  int samples = 0;
};

class WalkingPatternGenerator {
 public:
  // Throws GaitError for bad parameters or when a QP is not solved (infeasible bounds).
  WalkingPatternGenerator(const GaitPlan& plan, const WpgParams& params);

  // F^d, Z^d of a foot at t (nullopt in the air).
  std::optional<FootTarget> target(LegSide side, double t_s) const;
  // The COM of the pattern at t (x, y; z = com height).
  Eigen::Vector3d com_m(double t_s) const;
  Eigen::Vector2d global_zmp_m(double t_s) const;
  // Load share of footstep i at t (0 outside its stance).
  double share(std::size_t footstep, double t_s) const;
  const GaitPlan& plan() const { return plan_; }
  const WpgReport& report() const { return report_; }

  struct Piece {
    std::size_t footstep = 0;
    double t0_s = 0, t1_s = 0;
    int var = 0;  // first of its 6 coefficients (normalised time)
    bool double_support = false;
  };
  const std::vector<Piece>& pieces() const { return pieces_; }
  // ZMP of a piece and its first two time derivatives at t, one axis.
  Eigen::Vector3d piece_zmp(std::size_t piece, int axis, double t_s) const;

 private:
  void build_pieces();
  void solve_axis(int axis);
  int piece_at(std::size_t footstep, double t_s) const;

  const GaitPlan& plan_;
  WpgParams params_;
  std::vector<Piece> pieces_;
  std::vector<std::vector<int>> pieces_of_step_;
  std::array<Eigen::VectorXd, 2> coeffs_;
  std::array<std::vector<double>, 2> com_;  // sampled COM per axis
  int variables_ = 0;
  WpgReport report_;
};

}  // namespace plantar::gait
