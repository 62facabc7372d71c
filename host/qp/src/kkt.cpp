#include <plantar/qp/kkt.hpp>

#include <cmath>

namespace plantar::qp {

namespace {

// Residuals of one two-sided constraint lower <= v <= upper with multiplier y (y < 0: lower).
void side_residuals(double v, double lower, double upper, double y, KktResiduals& out) {
  out.primal = std::max({out.primal, lower - v, v - upper});
  if (y < 0) {
    const double slack = std::isfinite(lower) ? std::abs(v - lower) : kInf;
    out.dual = std::max(out.dual, std::isfinite(lower) ? 0.0 : -y);
    out.complementarity = std::max(out.complementarity, std::isfinite(slack) ? -y * slack : 0.0);
  } else if (y > 0) {
    const double slack = std::isfinite(upper) ? std::abs(upper - v) : kInf;
    out.dual = std::max(out.dual, std::isfinite(upper) ? 0.0 : y);
    out.complementarity = std::max(out.complementarity, std::isfinite(slack) ? y * slack : 0.0);
  }
}

}  // namespace

KktResiduals kkt_residuals(const Matrix& H, const Problem& p, const Vector& x, const Vector& y_eq,
                           const Vector& y_ineq, const Vector& y_bound) {
  KktResiduals out;
  Vector gradient = H * x + p.g;
  out.scale = std::max({1.0, gradient.cwiseAbs().maxCoeff(), p.g.cwiseAbs().maxCoeff()});
  const auto row_terms = [&](const RowMatrix& a, const Vector& y) {
    for (Index r = 0; r < a.rows(); ++r) {
      out.scale = std::max(out.scale, std::abs(y[r]) * a.row(r).cwiseAbs().maxCoeff());
    }
  };
  row_terms(p.A_eq, y_eq);
  row_terms(p.A, y_ineq);
  if (y_bound.size() > 0) {
    out.scale = std::max(out.scale, y_bound.cwiseAbs().maxCoeff());
  }
  if (p.A_eq.rows() > 0) {
    gradient += p.A_eq.transpose() * y_eq;
    out.primal = (p.A_eq * x - p.b_eq).cwiseAbs().maxCoeff();
  }
  if (p.A.rows() > 0) {
    gradient += p.A.transpose() * y_ineq;
    const Vector ax = p.A * x;
    for (Index r = 0; r < p.A.rows(); ++r) {
      side_residuals(ax[r], p.lower[r], p.upper[r], y_ineq[r], out);
    }
  }
  if (p.x_lower.size() == x.size()) {
    gradient += y_bound;
    for (Index k = 0; k < x.size(); ++k) {
      side_residuals(x[k], p.x_lower[k], p.x_upper[k], y_bound[k], out);
    }
  } else {
    out.dual = std::max(out.dual, y_bound.cwiseAbs().maxCoeff());
  }
  out.stationarity = gradient.cwiseAbs().maxCoeff();
  return out;
}

}  // namespace plantar::qp
