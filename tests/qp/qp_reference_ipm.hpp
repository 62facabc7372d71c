// An independent reference for the QP tests: a dense primal-dual interior-point method
// (Mehrotra predictor-corrector) on the one-sided form of the problem. It shares nothing with
// the Goldfarb-Idnani solver but the problem data: no active set, no factor updates, no
// Givens rotations. Rows are normalised (and zero rows checked) first, an equivalent problem.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Dense>

#include <plantar/qp/problem.hpp>

#include "qp_test_problems.hpp"

namespace plantar::qp::test {

struct IpmResult {
  bool converged = false;
  Vector x;
  double objective = 0;
  int iterations = 0;
};

// Largest constraint violation at x, rows normalised (the solver's max_violation measure).
inline double max_normalised_violation(const Problem& p, const Vector& x) {
  double worst = 0;
  for (Index r = 0; r < p.A_eq.rows(); ++r) {
    const double norm = p.A_eq.row(r).stableNorm();
    if (norm > 0) worst = std::max(worst, std::abs(p.A_eq.row(r).dot(x) - p.b_eq[r]) / norm);
  }
  for (Index r = 0; r < p.A.rows(); ++r) {
    const double norm = p.A.row(r).stableNorm();
    const double v = p.A.row(r).dot(x);
    if (norm > 0) worst = std::max({worst, (p.lower[r] - v) / norm, (v - p.upper[r]) / norm});
  }
  if (p.x_lower.size() == x.size()) {
    worst = std::max({worst, (p.x_lower - x).maxCoeff(), (x - p.x_upper).maxCoeff()});
  }
  return worst;
}

// Stops when the normalised residuals and the mean complementarity are below tol.
inline IpmResult reference_ipm(const Matrix& H, const Problem& p_in, double tol = 1e-12,
                               int max_iterations = 200) {
  // Rows with lower == upper are equalities: an interior point cannot live between two sides
  // that coincide, and two nearly parallel such rows then meet only in their exact
  // intersection (the problem as stated, not one relaxed by an interior tolerance).
  Problem p = p_in;
  for (Index r = 0; r < p.A.rows(); ++r) {
    if (p.lower[r] == p.upper[r]) {
      p.A_eq.conservativeResize(p.A_eq.rows() + 1, p.g.size());
      p.A_eq.bottomRows(1) = p.A.row(r);
      p.b_eq.conservativeResize(p.b_eq.size() + 1);
      p.b_eq[p.b_eq.size() - 1] = p.lower[r];
      p.lower[r] = -kInf;
      p.upper[r] = kInf;
    }
  }
  const OneSided c = one_sided(p);  // normals^T x >= rhs  <=>  G x <= h with G = -normals^T
  const Index n = p.g.size();
  Matrix G(c.rhs.size(), n);
  Vector h(c.rhs.size());
  Index m = 0;
  for (Index i = 0; i < c.rhs.size(); ++i) {
    const double norm = c.normals.col(i).norm();
    if (norm == 0.0 || !std::isfinite(norm)) {
      if (c.rhs[i] > 0) return {};  // 0 >= positive: infeasible
      continue;
    }
    G.row(m) = -c.normals.col(i).transpose() / norm;
    h[m] = -c.rhs[i] / norm;
    ++m;
  }
  G.conservativeResize(m, n);
  h.conservativeResize(m);
  Matrix E = p.A_eq;
  Vector b = p.b_eq;
  for (Index r = 0; r < E.rows(); ++r) {
    const double norm = E.row(r).norm();
    if (norm > 0) {
      E.row(r) /= norm;
      b[r] /= norm;
    }
  }
  const Index me = E.rows();
  Vector x = Vector::Zero(n), y = Vector::Zero(me);
  Vector s = (h - G * x).cwiseMax(1.0), z = Vector::Ones(m);
  const double scale = 1.0 + std::max(p.g.cwiseAbs().maxCoeff(), H.cwiseAbs().maxCoeff());
  IpmResult out;
  auto step_to_boundary = [](const Vector& v, const Vector& dv) {
    double alpha = 1.0;
    for (Index i = 0; i < v.size(); ++i) {
      if (dv[i] < 0) alpha = std::min(alpha, -v[i] / dv[i]);
    }
    return alpha;
  };
  for (int it = 0; it < max_iterations; ++it) {
    const Vector rd = H * x + p.g + E.transpose() * y + G.transpose() * z;
    const Vector rp = E * x - b;
    const Vector rc = G * x + s - h;
    const double mu = m > 0 ? s.dot(z) / static_cast<double>(m) : 0.0;
    const double res = std::max({rd.cwiseAbs().maxCoeff() / scale,
                                 me ? rp.cwiseAbs().maxCoeff() : 0.0,
                                 m ? rc.cwiseAbs().maxCoeff() : 0.0});
    out.iterations = it;
    if (res < tol && mu < tol) {
      out.converged = true;
      break;
    }
    const Vector w = z.cwiseQuotient(s);
    Matrix K = Matrix::Zero(n + me, n + me);
    K.topLeftCorner(n, n) = H + G.transpose() * w.asDiagonal() * G;
    K.topRightCorner(n, me) = E.transpose();
    K.bottomLeftCorner(me, n) = E;
    K.bottomRightCorner(me, me).diagonal().setConstant(-1e-14);  // redundant equalities
    const Eigen::PartialPivLU<Matrix> lu(K);
    // Solves the Newton system for a complementarity target r_comp (= S Z e's correction).
    auto newton = [&](const Vector& r_comp, Vector& dx, Vector& dy, Vector& ds, Vector& dz) {
      Vector rhs(n + me);
      const Vector t = (r_comp + z.cwiseProduct(rc)).cwiseQuotient(s);
      rhs.head(n) = -rd - G.transpose() * t;
      rhs.tail(me) = -rp;
      const Vector sol = lu.solve(rhs);
      dx = sol.head(n);
      dy = sol.tail(me);
      dz = t + w.cwiseProduct(G * dx);
      ds = -rc - G * dx;
    };
    Vector dx, dy, ds, dz;
    newton(-s.cwiseProduct(z), dx, dy, ds, dz);  // affine-scaling predictor
    const double a_aff = std::min(step_to_boundary(s, ds), step_to_boundary(z, dz));
    const double mu_aff =
        m > 0 ? (s + a_aff * ds).dot(z + a_aff * dz) / static_cast<double>(m) : 0.0;
    const double sigma = mu > 0 ? std::pow(mu_aff / mu, 3) : 0.0;
    const Vector r_comp = (-s.cwiseProduct(z) - ds.cwiseProduct(dz)).array() + sigma * mu;
    newton(r_comp, dx, dy, ds, dz);
    const double alpha =
        std::min(1.0, 0.995 * std::min(step_to_boundary(s, ds), step_to_boundary(z, dz)));
    if (!(dx.allFinite() && dz.allFinite() && ds.allFinite() && std::isfinite(alpha))) {
      break;  // the KKT matrix became singular: return the last finite iterate, unconverged
    }
    x += alpha * dx;
    y += alpha * dy;
    s += alpha * ds;
    z += alpha * dz;
  }
  out.x = x;
  out.objective = 0.5 * x.dot(H * x) + p.g.dot(x);
  return out;
}

}  // namespace plantar::qp::test
