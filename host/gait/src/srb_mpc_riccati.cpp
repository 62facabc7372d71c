// SrbMpc's Riccati path (MpcSolver::kRiccati): the stage-wise recursion of srb_riccati.hpp on
// a guessed active set, accepted only with a KKT certificate.
//
// The guess is the previous solve's active set (renamed per knot and foot when the contact
// schedule changed shape), then the empty set. With the guess held as equalities the recursion
// gives the minimiser on that face and its multipliers; when every other constraint holds and
// every multiplier is >= 0, KKT holds and, H being positive definite, this is the QP's unique
// optimum: the dense QP would return the same point. Otherwise the dense QP solves (its active
// set becomes the next guess). Tilt rows (state constraints) are not handled here: a guess
// holding one goes to the dense QP.
#include <cmath>

#include "plantar/gait/srb_mpc.hpp"
#include "srb_mpc_layout.hpp"

namespace plantar::gait {

namespace {

constexpr int kConstraintsPerFoot = 8;  // 6 contact rows, F_z lower and upper bound
constexpr double kFeasibilityTol = 1e-10;  // as qp::Settings: normalised violation

// Constraint c of a stance foot in the form n^T (fx, fy, fz, m_a) >= b.
struct FootConstraint {
  Eigen::Vector4d n;
  double b;
};

FootConstraint foot_constraint(int c, const MpcParams& p, const RobotParams& r) {
  const double mu = p.friction_coefficient;
  switch (c) {
    case 0: return {{-1, 0, mu, 0}, 0.0};             // f_x <= mu f_z (row 0, upper)
    case 1: return {{1, 0, mu, 0}, 0.0};              // f_x >= -mu f_z (row 1, lower)
    case 2: return {{0, -1, mu, 0}, 0.0};             // row 2, upper
    case 3: return {{0, 1, mu, 0}, 0.0};              // row 3, lower
    case 4: return {{0, 0, r.foot_toe_m, 1}, 0.0};    // m_a >= -toe f_z (row 4, lower)
    case 5: return {{0, 0, r.foot_heel_m, -1}, 0.0};  // m_a <= heel f_z (row 5, upper)
    case 6: return {{0, 0, 1, 0}, p.fz_min_N};        // bound_lower of f_z
    default: return {{0, 0, -1, 0}, -p.fz_max_N};     // bound_upper of f_z
  }
}

// The (stance block, constraint) of a dense-QP constraint id, or -1: a tilt row or a side
// the contact constraints do not have.
int block_constraint(const qp::ConstraintId& id, const SrbMpc::Layout& lay, int tilt_base) {
  using K = qp::ConstraintKind;
  if (id.kind == K::kBoundLower || id.kind == K::kBoundUpper) {
    for (std::size_t k = 0; k < lay.foot.size(); ++k) {
      for (std::size_t s = 0; s < 2; ++s) {
        if (lay.foot[k][s] >= 0 && id.index == lay.foot[k][s] + 2) {
          return lay.block[k][s] * kConstraintsPerFoot + (id.kind == K::kBoundLower ? 6 : 7);
        }
      }
    }
    return -1;
  }
  if (id.kind == K::kEquality || (tilt_base >= 0 && id.index >= tilt_base)) {
    return -1;
  }
  const int row = id.index % kRowsPerFoot;
  const bool upper_row = row == 0 || row == 2 || row == 5;
  if (upper_row != (id.kind == K::kUpper)) {
    return -1;
  }
  return id.index / kRowsPerFoot * kConstraintsPerFoot + row;
}

// Constraint c of the stance block (first variable `foot_var`) as the dense QP names it.
qp::ConstraintId dense_id(int c, int block, int foot_var) {
  using K = qp::ConstraintKind;
  if (c >= 6) {
    return {c == 6 ? K::kBoundLower : K::kBoundUpper, foot_var + 2};
  }
  const bool upper_row = c == 0 || c == 2 || c == 5;
  return {upper_row ? K::kUpper : K::kLower, block * kRowsPerFoot + c};
}

}  // namespace

bool SrbMpc::try_riccati_guess(const SrbState<double>& x0, std::span<const MpcKnot> knots,
                               const Layout& lay, const SrbHorizon& horizon, bool tilt,
                               std::span<const qp::ConstraintId> guess) {
  const std::size_t steps = knots.size();
  const int tilt_base = tilt ? kRowsPerFoot * lay.stance_blocks : -1;
  active_mask_.assign(static_cast<std::size_t>(lay.stance_blocks * kConstraintsPerFoot), 0);
  for (const qp::ConstraintId& id : guess) {
    const int bc = block_constraint(id, lay, tilt_base);
    if (bc < 0) {
      next_guess_.clear();
      return false;
    }
    active_mask_[static_cast<std::size_t>(bc)] = 1;
  }
  stage_active_.resize(guess.empty() ? 0 : steps);
  for (std::size_t k = 0; k < stage_active_.size(); ++k) {
    StageActive& act = stage_active_[k];
    int na = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      for (int c = 0; lay.block[k][s] >= 0 && c < kConstraintsPerFoot; ++c) {
        na += active_mask_[static_cast<std::size_t>(lay.block[k][s] * kConstraintsPerFoot + c)];
      }
    }
    act.normals.setZero(lay.count[k], na);
    act.rhs.resize(na);
    int col = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      for (int c = 0; lay.block[k][s] >= 0 && c < kConstraintsPerFoot; ++c) {
        if (active_mask_[static_cast<std::size_t>(lay.block[k][s] * kConstraintsPerFoot + c)]) {
          const FootConstraint fc = foot_constraint(c, params_, robot_);
          act.normals.block<4, 1>(lay.foot[k][s] - lay.offset[k], col) = fc.n;
          act.rhs(col++) = fc.b;
        }
      }
    }
  }
  if (!riccati_.solve(x0, horizon, stage_active_)) {
    next_guess_.clear();
    return false;
  }
  // KKT: the others hold, the active ones' multipliers are >= 0 (rounding: -1e-12 relative).
  // Meanwhile next_guess_ collects a repaired guess: the violated constraints added, those
  // with negative multipliers dropped.
  next_guess_.clear();
  bool kkt = true;
  u_stacked_.resize(lay.n);
  for (std::size_t k = 0; k < steps; ++k) {
    const SrbInputs& uk = riccati_.u()[k];
    if (!uk.allFinite()) {
      next_guess_.clear();
      return false;
    }
    u_stacked_.segment(lay.offset[k], lay.count[k]) = uk;
    int col = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      for (int c = 0; lay.block[k][s] >= 0 && c < kConstraintsPerFoot; ++c) {
        const FootConstraint fc = foot_constraint(c, params_, robot_);
        const qp::ConstraintId id = dense_id(c, lay.block[k][s], lay.foot[k][s]);
        if (active_mask_[static_cast<std::size_t>(lay.block[k][s] * kConstraintsPerFoot + c)]) {
          const auto& lambda = riccati_.multipliers()[k];
          if (lambda(col++) >= -1e-12 * std::max(1.0, lambda.cwiseAbs().maxCoeff())) {
            next_guess_.push_back(id);
          } else {
            kkt = false;
          }
          continue;
        }
        const double value = fc.n.dot(uk.segment<4>(lay.foot[k][s] - lay.offset[k])) - fc.b;
        if (!(value >= -kFeasibilityTol * fc.n.norm())) {
          next_guess_.push_back(id);
          kkt = false;
        }
      }
    }
    if (tilt) {
      const double lim = params_.tilt_limit_deg * kPi / 180.0;
      const SrbState<double>& xk = riccati_.x()[k];
      if (!(std::abs(xk(0)) <= lim && std::abs(xk(1)) <= lim)) {
        next_guess_.clear();  // a tilt row would be needed: the dense QP's case
        return false;
      }
    }
  }
  return kkt;
}

bool SrbMpc::try_riccati(const SrbState<double>& x0, std::span<const MpcKnot> knots,
                         const Layout& lay, std::span<const SrbMatrix<double>> a,
                         std::span<const SrbInputMatrix> b, const SrbState<double>& q_diag,
                         bool tilt) {
  targets_.resize(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) {
    targets_[k] = knots[k].reference;
  }
  const SrbHorizon horizon{a, b, targets_, q_diag, params_.force_weight_per_N2,
                           params_.moment_weight_per_N2m2};
  // The previous face, then up to kRepairs repaired guesses (violated constraints in,
  // negative multipliers out), each accepted only with its KKT certificate.
  constexpr int kRepairs = 2;
  guess_ = warm_;
  bool solved = false;
  for (int attempt = 0; attempt <= kRepairs && !solved; ++attempt) {
    solved = try_riccati_guess(x0, knots, lay, horizon, tilt, guess_);
    if (!solved) {
      if (next_guess_.empty() || next_guess_ == guess_) {
        break;
      }
      guess_ = next_guess_;
    }
  }
  if (!solved) {
    return false;
  }
  // The QP's objective (cost minus the free response's cost), as the dense solver reports it.
  double cost = 0;
  SrbState<double> free = x0;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    free = a[k] * free;
    const SrbState<double> e = riccati_.x()[k] - targets_[k];
    const SrbState<double> ef = free - targets_[k];
    cost += e.dot(q_diag.cwiseProduct(e)) - ef.dot(q_diag.cwiseProduct(ef));
    const SrbInputs& uk = riccati_.u()[k];
    for (Eigen::Index f = 0; f < uk.size(); f += kSrbInputsPerFoot) {
      cost += params_.force_weight_per_N2 * uk.segment<3>(f).squaredNorm() +
              params_.moment_weight_per_N2m2 * uk(f + 3) * uk(f + 3);
    }
  }
  solution_.report = qp::SolveReport{};
  solution_.report.status = qp::Status::kOptimal;
  solution_.report.objective = cost;
  solution_.report.active_constraints = static_cast<int>(guess_.size());
  solution_.variables = lay.n;
  publish(x0, knots, lay, a, b, u_stacked_, guess_, tilt);
  solution_.riccati = true;
  return true;
}

}  // namespace plantar::gait
