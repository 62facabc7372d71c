#include "plantar/sole/contact.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "plantar/sole/errors.hpp"

namespace plantar::sole {
namespace {

// Ground normal is z; components (x, y) are tangential.
Eigen::Vector3d project_onto_laws(const Eigen::Vector3d& y, double radius) {
  Eigen::Vector3d p;
  p.z() = std::max(0.0, y.z());
  const double t = y.head<2>().norm();
  p.head<2>() = t <= radius ? y.head<2>() : ((radius / t) * y.head<2>()).eval();
  return p;
}

// One contact's problem: delta = b + W F.
struct Local {
  Eigen::Matrix3d w;
  Eigen::Vector3d b;
  double mu;
  double rho;

  // Alart-Curnier function: F - Pi_AC(F - rho delta), disk radius mu max(0, y_n).
  Eigen::Vector3d ac(const Eigen::Vector3d& f) const {
    const Eigen::Vector3d y = f - rho * (b + w * f);
    return f - project_onto_laws(y, mu * std::max(0.0, y.z()));
  }

  // A generalised Jacobian of ac().
  Eigen::Matrix3d ac_jacobian(const Eigen::Vector3d& f) const {
    const Eigen::Vector3d y = f - rho * (b + w * f);
    const double radius = mu * std::max(0.0, y.z());
    Eigen::Matrix3d dpi = Eigen::Matrix3d::Zero();
    if (y.z() > 0) {
      dpi(2, 2) = 1;
    }
    const Eigen::Vector2d yt = y.head<2>();
    const double t = yt.norm();
    if (t <= radius) {
      dpi.topLeftCorner<2, 2>().setIdentity();
    } else {
      const Eigen::Vector2d dir = yt / t;
      dpi.topLeftCorner<2, 2>() =
          (radius / t) * (Eigen::Matrix2d::Identity() - dir * dir.transpose());
      if (y.z() > 0) {
        dpi.topRightCorner<2, 1>() = mu * dir;
      }
    }
    return Eigen::Matrix3d::Identity() - dpi * (Eigen::Matrix3d::Identity() - rho * w);
  }
};

struct LocalResult {
  Eigen::Vector3d force;
  bool converged;
};

// Damped generalised Newton on the Alart-Curnier function from `start`.
LocalResult slip_newton(const Local& p, Eigen::Vector3d f, int max_iterations) {
  // Force scale: the current force or the one that closes the normal gap (not rho |b|, which a
  // long slip makes arbitrarily large).
  const double scale = std::max(f.norm(), p.rho * std::abs(p.b.z()));
  Eigen::Vector3d phi = p.ac(f);
  for (int k = 0; k < max_iterations; ++k) {
    const double norm = phi.norm();
    if (norm <= 1e-14 * scale) {
      return {f, true};
    }
    const Eigen::Vector3d step = p.ac_jacobian(f).fullPivLu().solve(-phi);
    double alpha = 1;
    Eigen::Vector3d trial = f + step, trial_phi = p.ac(trial);
    for (int halvings = 0; halvings < 30 && trial_phi.norm() > (1 - 1e-4 * alpha) * norm;
         ++halvings) {
      alpha *= 0.5;
      trial = f + alpha * step;
      trial_phi = p.ac(trial);
    }
    f = trial;
    phi = trial_phi;
  }
  return {f, phi.norm() <= 1e-10 * scale};
}

// Exact solution of one contact: open, stick, or slip (from `previous` if it was touching).
LocalResult solve_local(const Local& p, const Eigen::Matrix3d& w_inverse,
                        const Eigen::Vector3d& previous, int max_iterations) {
  if (p.b.z() >= 0) {
    return {Eigen::Vector3d::Zero(), true};
  }
  const Eigen::Vector3d stick = -(w_inverse * p.b);
  if (stick.z() > 0 && stick.head<2>().norm() <= p.mu * stick.z()) {
    return {stick, true};
  }
  Eigen::Vector3d start = previous;
  if (!(start.z() > 0)) {
    start = project_onto_laws(stick, p.mu * std::max(stick.z(), 0.0));
    if (!(start.z() > 0)) {
      start.z() = -p.b.z() / p.w(2, 2);
    }
  }
  return slip_newton(p, start, max_iterations);
}

ContactState classify(const Eigen::Vector3d& f, double mu) {
  if (!(f.z() > 0)) {
    return ContactState::kOpen;
  }
  return f.head<2>().norm() >= (1 - 1e-9) * mu * f.z() ? ContactState::kSlip : ContactState::kStick;
}

void check_problem(const ContactProblem& p, std::size_t count, const Eigen::VectorXd& forces) {
  const bool finite = p.pose.origin_m.allFinite() && p.pose.rotation.allFinite() &&
                      std::isfinite(p.friction_coefficient);
  if (!finite) {
    throw ContactError("contact: non-finite pose or friction coefficient");
  }
  if (p.friction_coefficient < 0) {
    throw ContactError("contact: friction coefficient < 0");
  }
  const double orthogonality =
      (p.pose.rotation.transpose() * p.pose.rotation - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-9 || p.pose.rotation.determinant() < 0) {
    throw ContactError("contact: the foot orientation is not a rotation matrix");
  }
  if (p.reference_m.size() != count) {
    throw ContactError("contact: " + std::to_string(p.reference_m.size()) +
                       " reference points for " + std::to_string(count) + " contacts");
  }
  for (const auto& q : p.reference_m) {
    if (!q.allFinite()) {
      throw ContactError("contact: non-finite reference point");
    }
  }
  if (forces.size() != 0 &&
      (forces.size() != 3 * static_cast<Eigen::Index>(count) || !forces.allFinite())) {
    throw ContactError("contact: the warm start needs 3 finite forces per contact");
  }
}

// Everything of one solve that does not change during the sweeps.
struct Frame {
  Eigen::Matrix3d r;
  std::vector<Eigen::Vector3d> free_delta;  // O + R p - Q
  std::vector<Eigen::Matrix3d> w;           // W_aa = R C_aa R^T
  std::vector<Eigen::Matrix3d> w_inverse;
  std::vector<double> rho;
};

Frame make_frame(const ContactProblem& p, const std::vector<Eigen::Vector3d>& free,
                 const Eigen::MatrixXd& c) {
  Frame fr;
  fr.r = p.pose.rotation;
  for (std::size_t a = 0; a < free.size(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    Eigen::Vector3d q(p.reference_m[a].x(), p.reference_m[a].y(), 0.0);
    fr.free_delta.emplace_back(p.pose.origin_m + fr.r * free[a] - q);
    const Eigen::Matrix3d w = fr.r * c.block<3, 3>(i, i) * fr.r.transpose();
    fr.w.push_back(w);
    fr.w_inverse.emplace_back(w.llt().solve(Eigen::Matrix3d::Identity()));
    fr.rho.push_back(3.0 / w.trace());
  }
  return fr;
}

double natural_map_residual(const Frame& fr, const Eigen::VectorXd& forces,
                            const Eigen::VectorXd& u, double mu) {
  double r2 = 0;
  for (std::size_t a = 0; a < fr.free_delta.size(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    const Eigen::Vector3d f = forces.segment<3>(i);
    const Eigen::Vector3d delta = fr.free_delta[a] + fr.r * u.segment<3>(i);
    const Eigen::Vector3d y = f - fr.rho[a] * delta;
    r2 += (f - project_onto_laws(y, mu * std::max(0.0, f.z()))).squaredNorm();
  }
  const double norm = forces.norm();
  return r2 == 0 ? 0.0 : (norm > 0 ? std::sqrt(r2) / norm : HUGE_VAL);
}

// u = C f with f the sole-frame forces.
Eigen::VectorXd sole_displacements(const Eigen::MatrixXd& c, const Eigen::Matrix3d& r,
                                   const Eigen::VectorXd& forces) {
  Eigen::VectorXd f(forces.size());
  for (Eigen::Index i = 0; i < forces.size(); i += 3) {
    f.segment<3>(i) = r.transpose() * forces.segment<3>(i);
  }
  return c * f;
}

// Stage 1: the exact solution when every contact is either stuck (delta = 0) or open (F = 0).
// Stuck: u_K = g_K = -R^T delta_free_K (sole frame), so f_K = (C_KK)^-1 g_K with
// (C_KK)^-1 = K_KK - K_KO K_OO^-1 K_OK. Returns false if the open block cannot be factored.
bool solve_stuck_or_open(const Frame& fr, const Eigen::MatrixXd& k,
                         const std::vector<ContactState>& guess, detail::OpenBlockFactor& k_oo,
                         Eigen::VectorXd& forces) {
  const auto n = k.rows();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::vector<int> open;
  for (std::size_t a = 0; a < guess.size(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    if (guess[a] == ContactState::kStick) {
      g.segment<3>(i) = -(fr.r.transpose() * fr.free_delta[a]);
    } else {
      for (int c = 0; c < 3; ++c) {
        open.push_back(static_cast<int>(i) + c);
      }
    }
  }
  Eigen::VectorXd f = k * g;  // K_KK g_K on K, K_OK g_K on O
  if (!open.empty()) {
    const Eigen::VectorXd y_o = f(open);
    Eigen::VectorXd z_o;
    if (!k_oo.solve(k, open, y_o, z_o)) {
      return false;
    }
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    z(open) = z_o;
    f -= k * z;  // - K_KO K_OO^-1 K_OK g_K on K
    f(open).setZero();
  }
  forces.resize(n);
  for (Eigen::Index i = 0; i < n; i += 3) {
    forces.segment<3>(i) = fr.r * f.segment<3>(i);
  }
  return forces.allFinite();
}

// The next guess from a stage-1 solution: a stuck contact that pulls opens, an open one that
// penetrates sticks; false if a stuck force leaves the cone (a slip: stage 2's job) or nothing
// changes.
bool next_guess(const Eigen::VectorXd& forces, const Frame& fr, const Eigen::VectorXd& u, double mu,
                std::vector<ContactState>& guess) {
  bool changed = false;
  for (std::size_t a = 0; a < guess.size(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    const Eigen::Vector3d f = forces.segment<3>(i);
    if (guess[a] == ContactState::kStick) {
      if (f.z() <= 0) {
        guess[a] = ContactState::kOpen;
        changed = true;
      } else if (f.head<2>().norm() > mu * f.z()) {
        return false;
      }
    } else if ((fr.free_delta[a] + fr.r * u.segment<3>(i)).z() < 0) {
      guess[a] = ContactState::kStick;
      changed = true;
    }
  }
  return changed;
}

// Forces moved into the admissible set (F_n >= 0, |F_t| <= mu F_n): a start for stage 2.
Eigen::VectorXd admissible(Eigen::VectorXd forces, double mu) {
  for (Eigen::Index i = 0; i < forces.size(); i += 3) {
    forces.segment<3>(i) =
        project_onto_laws(forces.segment<3>(i), mu * std::max(0.0, forces(i + 2)));
  }
  return forces;
}

}  // namespace

bool detail::OpenBlockFactor::solve(const Eigen::MatrixXd& k, const std::vector<int>& open,
                                    const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!valid_ || open != open_) {
    const Eigen::MatrixXd block = k(open, open);
    llt_.compute(block);
    open_ = open;
    valid_ = llt_.info() == Eigen::Success;
    if (!valid_) {
      return false;
    }
  }
  x = llt_.solve(rhs);
  return true;
}

const char* to_string(ContactState state) {
  switch (state) {
    case ContactState::kOpen:
      return "open";
    case ContactState::kStick:
      return "stick";
    case ContactState::kSlip:
      return "slip";
  }
  return "?";
}

ContactSolver::ContactSolver(const CondensedSole& sole, ContactOptions options)
    : sole_(sole), options_(options) {
  for (const int n : sole.contact_nodes()) {
    free_positions_.push_back(sole.mesh().nodes_m[static_cast<std::size_t>(n)]);
  }
}

double ContactSolver::residual(const ContactProblem& problem, const Eigen::VectorXd& force) const {
  check_problem(problem, contact_count(), force);
  const Frame fr = make_frame(problem, free_positions_, sole_.compliance());
  return natural_map_residual(fr, force, sole_displacements(sole_.compliance(), fr.r, force),
                              problem.friction_coefficient);
}

ContactSolution ContactSolver::solve(const ContactProblem& problem, const Eigen::VectorXd& warm,
                                     double tolerance) const {
  check_problem(problem, contact_count(), warm);
  if (!(tolerance > 0)) {
    tolerance = options_.relative_tolerance;
  }
  const std::size_t m = contact_count();
  const Frame fr = make_frame(problem, free_positions_, sole_.compliance());
  const double mu = problem.friction_coefficient;
  ContactSolution s;
  s.force_N = warm.size() == 0 ? Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(m)) : warm;
  Eigen::VectorXd u = sole_displacements(sole_.compliance(), fr.r, s.force_N);
  s.residual = natural_map_residual(fr, s.force_N, u, mu);
  if (s.residual > tolerance && mu > 0 && options_.active_set_iterations > 0) {
    std::vector<ContactState> guess(m);
    for (std::size_t a = 0; a < m; ++a) {  // touching now (at the warm forces) -> stuck
      const auto i = 3 * static_cast<Eigen::Index>(a);
      const bool pressed =
          s.force_N(i + 2) > 0 || (fr.free_delta[a] + fr.r * u.segment<3>(i)).z() < 0;
      guess[a] = pressed ? ContactState::kStick : ContactState::kOpen;
    }
    Eigen::VectorXd f;
    for (int k = 0; k < options_.active_set_iterations; ++k) {
      ++s.active_set_solves;
      if (!solve_stuck_or_open(fr, sole_.surface_stiffness(), guess, open_block_, f)) {
        break;
      }
      const Eigen::VectorXd uf = sole_displacements(sole_.compliance(), fr.r, f);
      const double r = natural_map_residual(fr, f, uf, mu);
      if (r <= tolerance || r < s.residual) {
        s.force_N = f;
        u = uf;
        s.residual = r;
      }
      if (r <= tolerance) {
        s.direct = true;
        break;
      }
      if (!next_guess(f, fr, uf, mu, guess)) {
        break;
      }
    }
    if (!s.direct) {  // stage 2 starts from the admissible part of the best guess
      s.force_N = admissible(s.force_N, mu);
      u = sole_displacements(sole_.compliance(), fr.r, s.force_N);
      s.residual = natural_map_residual(fr, s.force_N, u, mu);
    }
  }
  while (s.residual > tolerance && s.sweeps < options_.max_sweeps) {
    ++s.sweeps;
    for (std::size_t a = 0; a < m; ++a) {
      const auto i = 3 * static_cast<Eigen::Index>(a);
      const Eigen::Vector3d old = s.force_N.segment<3>(i);
      const Local local{fr.w[a], fr.free_delta[a] + fr.r * u.segment<3>(i) - fr.w[a] * old, mu,
                        fr.rho[a]};
      const LocalResult next =
          solve_local(local, fr.w_inverse[a], old, options_.max_local_iterations);
      s.local_failures += next.converged ? 0 : 1;
      const Eigen::Vector3d change = next.force - old;
      if (change.isZero(0.0)) {
        continue;
      }
      s.force_N.segment<3>(i) = next.force;
      u.noalias() += sole_.compliance().middleCols<3>(i) * (fr.r.transpose() * change);
    }
    s.residual = natural_map_residual(fr, s.force_N, u, mu);
    if (s.residual <= tolerance) {  // confirm without the round-off of the running updates
      u = sole_displacements(sole_.compliance(), fr.r, s.force_N);
      s.residual = natural_map_residual(fr, s.force_N, u, mu);
    }
  }
  if (!(s.residual <= tolerance)) {
    std::ostringstream msg;
    msg << "contact: no convergence in " << s.sweeps << " Gauss-Seidel sweeps (relative residual "
        << s.residual << " > " << tolerance << ", " << s.local_failures
        << " local Newton failures)";
    throw ContactError(msg.str());
  }
  s.delta_m.resize(3 * static_cast<Eigen::Index>(m));
  s.position_m.resize(3 * static_cast<Eigen::Index>(m));
  for (std::size_t a = 0; a < m; ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    s.delta_m.segment<3>(i) = fr.free_delta[a] + fr.r * u.segment<3>(i);
    s.position_m.segment<3>(i) =
        problem.pose.origin_m + fr.r * (free_positions_[a] + u.segment<3>(i));
    s.state.push_back(classify(s.force_N.segment<3>(i), mu));
  }
  return s;
}

}  // namespace plantar::sole
