// Single-rigid-body MPC of seed 003 §4.2 (the convex MPC of MIT Cheetah): over a horizon of
// `knots` intervals (1.0 s by default) find the stance feet's ground forces and ankle moments
// that make the linearised SRB (srb_dynamics.hpp) track the COM and posture reference,
//   min sum_i (x_{i+1} - r_{i+1})^T Q (x_{i+1} - r_{i+1}) + u_i^T R u_i
//   s.t. F_z,min <= f_z <= F_z,max, |f_x| <= mu f_z, |f_y| <= mu f_z (friction pyramid),
//        -toe f_z <= m_a <= heel f_z (ZMP inside the foot), optionally |roll|, |pitch| <= limit,
// and apply the first knot's inputs (re-solved every control period, 1 ms).
//
// Two solvers, one optimum (MpcSolver; default kRiccati):
//  * kDense: the inputs of swing feet are eliminated, the states condensed away (dense QP in
//    the stance inputs only, O(N^2) to build, O(N^3) to factorise), and the QP solved by the
//    project's Goldfarb-Idnani solver (host/qp), warm-started from the previous active set,
//    renamed per (knot, foot) when the contact schedule over the horizon changed shape. The
//    Hessian blocks come from the backward recursion
//      Lambda_{j,k} = Q Phi(j,k) B_k + A_{j+1}^T Lambda_{j+1,k},   H_{jk} = B_j^T Lambda_{j,k},
//    the gradient from lambda_k = Q e_k + A_{k+1}^T lambda_{k+1}, g_k = B_k^T lambda_k (e: free
//    response minus reference).
//  * kRiccati: the stage-wise form by a Riccati recursion (srb_riccati.hpp, O(N)) on a guessed
//    active set, the previous solve's (renamed the same way: the shift across schedule
//    changes) and up to two repairs of it, held as equalities; accepted only with a KKT
//    certificate (every other constraint holds, every multiplier >= 0), which makes it the
//    QP's unique optimum.
//    Otherwise the dense QP solves and its active set is the next guess. On the recorded walk
//    the recursion answers 98.8-99.7 % of the solves (bench_gait BM_SrbMpcWalk).
// A 1 ms discretisation of the 1.0 s horizon (1000 knots) is beyond both; knots of 50 ms are
// what MIT's controller uses (30-40 ms).
//
// Failure is a typed status, never NaN: an infeasible QP (only possible with the tilt bound), an
// iteration limit, or non-finite input hold the last feasible forces of the feet still in
// stance (zero for the others) and say so.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "plantar/common/biped.hpp"
#include "plantar/common/srb_dynamics.hpp"
#include "plantar/gait/params.hpp"
#include "plantar/gait/srb_riccati.hpp"
#include "plantar/qp/solver.hpp"

namespace plantar::gait {

enum class MpcStatus {
  kOptimal,
  kNoStance,        // no foot on the ground at the first knot: zero forces (not a failure)
  kInfeasible,      // fallback: last feasible forces held
  kIterationLimit,  // fallback
  kBadInput,        // fallback: non-finite state or knots
};
const char* to_string(MpcStatus status);
inline bool is_fallback(MpcStatus s) {
  return s == MpcStatus::kInfeasible || s == MpcStatus::kIterationLimit ||
         s == MpcStatus::kBadInput;
}

// kDense: the condensed QP every solve. kRiccati: the stage-wise Riccati recursion (O(N) in the
// knots, srb_riccati.hpp) first; when its unconstrained optimum violates a contact or tilt
// constraint, the condensed QP (warm-started) solves. Both give the same optimum.
enum class MpcSolver { kDense, kRiccati };
const char* to_string(MpcSolver solver);

struct MpcFoot {
  bool stance = false;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // ankle, world
  Eigen::Vector3d ankle_axis_world = Eigen::Vector3d::UnitY();
};

// Interval i: from knot time t_i over dt_s with these contacts; reference is the state wanted at
// its end (x_{i+1}).
struct MpcKnot {
  double dt_s = 0.05;
  std::array<MpcFoot, 2> feet;
  SrbState<double> reference = SrbState<double>::Zero();
  Eigen::Vector3d com_for_lever_m = Eigen::Vector3d::Zero();  // lever r = foot - this
};

struct MpcSolution {
  MpcStatus status = MpcStatus::kNoStance;
  std::array<AnkleWrench<double>, 2> wrench;  // first knot, world (what to apply now)
  // Every knot's inputs (fx, fy, fz, m_a per foot; zero for swing feet), for checks and plots.
  std::vector<Eigen::Matrix<double, 8, 1>> inputs;
  std::vector<SrbState<double>> predicted;  // x_1 .. x_N
  qp::SolveReport report;
  int variables = 0;
  int inequalities = 0;
  bool warm_started = false;
  bool riccati = false;  // answered by the Riccati recursion (no constraint active)
};

class SrbMpc {
 public:
  SrbMpc(const MpcParams& params, const RobotParams& robot,
         MpcSolver solver = MpcSolver::kRiccati);
  MpcSolver solver() const { return solver_; }

  // Solves for the knots (their count need not equal params.knots). Never throws for bad
  // numbers: see MpcStatus.
  const MpcSolution& solve(const SrbState<double>& x0, std::span<const MpcKnot> knots);
  const MpcSolution& last() const { return solution_; }
  const MpcParams& params() const { return params_; }
  const SrbBody<double>& body() const { return body_; }

 public:
  struct Layout;  // private to the implementation (src/srb_mpc_layout.hpp)

 private:
  void fallback(MpcStatus status, std::span<const MpcKnot> knots);
  bool try_riccati(const SrbState<double>& x0, std::span<const MpcKnot> knots, const Layout& lay,
                   std::span<const SrbMatrix<double>> a, std::span<const SrbInputMatrix> b,
                   const SrbState<double>& q_diag, bool tilt);
  bool try_riccati_guess(const SrbState<double>& x0, std::span<const MpcKnot> knots,
                         const Layout& lay, const SrbHorizon& horizon, bool tilt,
                         std::span<const qp::ConstraintId> guess);
  void publish(const SrbState<double>& x0, std::span<const MpcKnot> knots, const Layout& lay,
               std::span<const SrbMatrix<double>> a, std::span<const SrbInputMatrix> b,
               const qp::Vector& u, std::span<const qp::ConstraintId> active, bool tilt);
  qp::Solver& solver_for(int n, int m);

  MpcParams params_;
  RobotParams robot_;
  MpcSolver solver_;
  SrbRiccati riccati_;
  std::vector<SrbState<double>> targets_;
  qp::Vector u_stacked_;
  std::vector<qp::ConstraintId> guess_, next_guess_;
  std::vector<std::uint8_t> active_mask_;
  std::vector<StageActive> stage_active_;
  SrbBody<double> body_;
  MpcSolution solution_;
  std::array<AnkleWrench<double>, 2> last_feasible_;
  std::array<bool, 2> last_feasible_stance_{false, false};
  std::map<std::pair<int, int>, std::unique_ptr<qp::Solver>> solvers_;
  std::pair<int, int> last_shape_{-1, -1};
  std::vector<qp::ConstraintId> warm_;
  // The last optimal solve's layout, to rename its active set when the next shape differs.
  std::vector<std::array<int, 2>> last_foot_, last_block_;
  int last_tilt_base_ = -1;
};

// The SRB state of a measured robot: roll, pitch, yaw of R, COM, world angular velocity,
// velocity, gravity.
SrbState<double> srb_state(const Eigen::Vector3d& com_m, const Eigen::Matrix3d& rotation,
                           const Eigen::Vector3d& omega_world, const Eigen::Vector3d& velocity_mps,
                           double gravity_mps2);

}  // namespace plantar::gait
