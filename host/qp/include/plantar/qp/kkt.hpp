// Karush-Kuhn-Tucker residuals of a candidate QP solution (problem.hpp conventions), computed
// from the problem data alone: an independent check of any solver's answer.
#pragma once

#include <algorithm>

#include <plantar/qp/problem.hpp>

namespace plantar::qp {

struct KktResiduals {
  double stationarity = 0;     // max |H x + g + A_eq^T y_eq + A^T y_ineq + y_bound|
  double primal = 0;           // max constraint violation (absolute, in constraint units)
  double dual = 0;             // max wrong-sign multiplier (e.g. y < 0 on a row with no lower)
  double complementarity = 0;  // max |y| * distance of the side it belongs to
  // The size of the terms stationarity balances: max(1, |g|, |H x|, |y_r| |a_r| over all rows
  // and bounds). Residuals are judged relative to it (Settings::kkt_tol): two nearly parallel
  // rows met in their exact intersection carry multipliers of 1e10 whose rounding is 1e-5.
  double scale = 1;

  double max() const { return std::max({stationarity, primal, dual, complementarity}); }
};

KktResiduals kkt_residuals(const Matrix& H, const Problem& p, const Vector& x, const Vector& y_eq,
                           const Vector& y_ineq, const Vector& y_bound);

}  // namespace plantar::qp
