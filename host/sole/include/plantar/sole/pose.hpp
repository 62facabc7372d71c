// Foot pose on a soft sole (seed 000 §III-B/C): Newton on the sole position O_l and
// orientation Upsilon = (roll, pitch, yaw) so that the contact forces of the frictional contact
// problem (contact.hpp) give the desired total force F^d, ZMP Z^d and zero vertical torque about
// Z^d (eq. 17-19); then the ankle reference P_a = O_l + R ^lP_a (eq. 20).
//
// Residual Psi = [F_tot - F^d (N); Z - Z^d (m, ground plane); Gamma_Zd,n (N m)] with
//   F_tot = sum F_a, Z = sum P_t,a F_n,a / sum F_n,a,
//   Gamma_Zd,n = sum (P_x,a - Z^d_x) F_y,a - (P_y,a - Z^d_y) F_x,a.
// Jacobian: forward finite differences of the contact solution (6 warm-started solves at a tight
// tolerance) at the first step of a stance and whenever the quasi-Newton model fails; between
// those, Broyden's rank-one update of the previous Jacobian (kept from step to step: a warm
// control step costs a few contact solves). The contact tolerance follows the Newton residual
// (loose far from the solution, the final one near it). Steps are damped by a backtracking line
// search on the scaled residual.
//
// Tangential reference points Q (eq. 14): the previous step's deformed positions of the contact
// nodes; at the first step of a stance (begin_stance) eq. 21: Q_t = t O^ini + t R(roll, pitch,
// psi^ini) ^lP^free, where roll and pitch are the current Newton iterate's.
//
// A step either succeeds and replaces the state, or throws (PoseError, ContactError) and leaves
// the state exactly as it was.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "plantar/common/rotations.hpp"
#include "plantar/common/zmp.hpp"
#include "plantar/sole/contact.hpp"
#include "plantar/sole/fem.hpp"

namespace plantar::sole {

struct PoseOptions {
  double force_tolerance_rel = 1e-6;  // |F - F^d| <= this * |F^d|
  double zmp_tolerance_m = 1e-6;
  double torque_tolerance_Nm = 1e-6;
  int max_iterations = 40;
  double loose_contact_tolerance = 1e-4;  // contact tolerance far from the solution
  double jacobian_contact_tolerance = 1e-11;
  double fd_step_m = 1e-8;
  double fd_step_rad = 1e-7;
  double max_compression_ratio = 0.5;  // of the thickness: the small-strain limit we accept
  double friction_margin = 0.05;       // |F^d_t| <= (1 - margin) mu F^d_n
  double zmp_margin_m = 1e-3;          // Z^d at least this far inside the footprint
};

struct StanceTarget {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // F^d, world (ground on the sole)
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();    // Z^d, world ground plane
};

struct FootPose {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // O_l
  RollPitchYaw<double> orientation;                    // Upsilon
  Eigen::Matrix3d rotation() const { return rotation_from_rpy(orientation); }
};

struct PoseSolution {
  FootPose pose;
  Eigen::Vector3d ankle_position_m = Eigen::Vector3d::Zero();  // eq. 20, world
  ContactSolution contact;
  Eigen::Vector3d total_force_N = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();
  double vertical_torque_Nm = 0;  // about Z^d
  double max_compression_m = 0;   // largest thickness loss at a contact node (sole frame)
  double max_displacement_m = 0;  // largest |U_S| at a contact node
  double contact_area_m2 = 0;     // tributary area of the touching contact nodes
  int iterations = 0;             // Newton steps
  int contact_solves = 0;
  int jacobian_evaluations = 0;  // finite-difference Jacobians (6 solves each)
  int contact_sweeps = 0;        // Gauss-Seidel sweeps over all its contact solves
};

class PoseEstimator {
 public:
  // `ankle_in_sole_m`: ^lP_a. Throws PoseError(kInvalidTarget) for a negative friction
  // coefficient or a non-finite ankle.
  PoseEstimator(const CondensedSole& sole, double friction_coefficient,
                const Eigen::Vector3d& ankle_in_sole_m, PoseOptions pose_options = {},
                ContactOptions contact_options = {});

  // First contact (§III-C): the foot's position just before it (only x, y are used) and yaw.
  void begin_stance(const Eigen::Vector2d& origin_ini_m, double yaw_ini_rad);
  // Take-off: the next step() needs a begin_stance() again.
  void end_stance();
  bool in_stance() const { return state_.in_stance; }

  // One control step. Throws PoseError: kInvalidTarget (non-finite, F^d_n <= 0, not in stance),
  // kForceBeyondCapacity (outside the friction cone with margin, or compressing the sole by more
  // than max_compression_ratio of its thickness), kZmpOutsideSole, kNotConverged; ContactError
  // if the contact problem cannot be solved. The state is unchanged when it throws.
  const PoseSolution& step(const StanceTarget& target);

  // The last successful solution (nullopt before the first one of a stance).
  const std::optional<PoseSolution>& last() const { return state_.last; }

  // Every node of the mesh at the last solution, world frame: O + R (X + U) (recovers U_I).
  std::vector<Eigen::Vector3d> deformed_mesh() const;

  // Ankle with a rigid sole at the same footprint: flat on the ground at the first contact's
  // (x, y) and yaw (the reference the soft-sole corrections are measured against).
  Eigen::Vector3d rigid_ankle_position_m() const;

  // Largest normal force the sole may carry (flat, bonded): max_compression_ratio * thickness *
  // its bonded stiffness.
  double normal_capacity_N() const { return capacity_N_; }
  double thickness_m() const { return thickness_m_; }
  const ContactSolver& contact_solver() const { return solver_; }

 private:
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;

  struct State {
    bool in_stance = false;
    bool first_step = true;
    Eigen::Vector2d origin_ini_m = Eigen::Vector2d::Zero();
    double yaw_ini_rad = 0;
    Vector6d pose = Vector6d::Zero();  // O_l, roll, pitch, yaw
    Eigen::VectorXd forces_N;          // warm start
    std::vector<Eigen::Vector2d> references_m;
    Matrix6d jacobian = Matrix6d::Zero();
    bool jacobian_valid = false;
    std::optional<PoseSolution> last;
  };

  struct Evaluation {
    Vector6d residual;
    ContactSolution contact;
    double tolerance;
  };

  struct Counters {
    int iterations = 0;
    int solves = 0;
    int sweeps = 0;
    int jacobians = 0;
  };

  struct NewtonResult {
    Vector6d x;
    Evaluation e;
    Counters counters;
  };

  static constexpr int kFootprintCapacity = 1024;
  using Footprint = ConvexPolygon<double, kFootprintCapacity>;

  void check_target(const StanceTarget& target, const State& state) const;
  void check_compression(const PoseSolution& solution) const;
  [[noreturn]] void fail_not_converged(const StanceTarget& target, const Vector6d& pose,
                                       const Evaluation& e, const std::string& why) const;
  double contact_tolerance(double scaled_error) const;
  NewtonResult newton(State& state, const StanceTarget& target) const;
  bool newton_step(State& state, const StanceTarget& target, Vector6d& pose, Evaluation& current,
                   double error, Counters& counters) const;
  ContactProblem problem(const State& state, const Vector6d& pose) const;
  static Vector6d residual_of(const ContactSolution& contact, const StanceTarget& target);
  Evaluation evaluate(const State& state, const StanceTarget& target, const Vector6d& pose,
                      const Eigen::VectorXd& warm, double tolerance, Counters& counters) const;
  Matrix6d finite_difference_jacobian(const State& state, const StanceTarget& target,
                                      const Vector6d& pose, const Eigen::VectorXd& warm,
                                      Counters& counters) const;
  double scaled_error(const Vector6d& residual, const StanceTarget& target) const;
  PoseSolution finish(const StanceTarget& target, const Vector6d& pose, const Evaluation& e) const;

  CondensedSole sole_;
  ContactSolver solver_;
  double mu_;
  Eigen::Vector3d ankle_in_sole_m_;
  PoseOptions options_;
  std::vector<double> node_area_m2_;            // tributary bottom area per contact node
  std::shared_ptr<const Footprint> footprint_;  // convex hull of the bottom, sole frame
  double thickness_m_ = 0;
  double bonded_stiffness_N_per_m_ = 0;
  double capacity_N_ = 0;
  State state_;
};

}  // namespace plantar::sole
