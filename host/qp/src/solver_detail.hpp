// Helpers shared by the solver's translation units (solver.cpp, solver_setup.cpp).
#pragma once

#include <Eigen/Jacobi>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <plantar/qp/solver.hpp>

namespace plantar::qp::detail {


inline constexpr std::uint8_t kLowerFlag = 1;
inline constexpr std::uint8_t kUpperFlag = 2;
// A side taken as satisfied for the rest of the solve (dependent and barely violated).
inline constexpr std::uint8_t kLowerIgnored = 4;
inline constexpr std::uint8_t kUpperIgnored = 8;

// lower may be -inf, upper may be +inf; neither may be NaN or the opposite infinity.
inline bool sides_valid(const Vector& lower, const Vector& upper) {
  for (Index i = 0; i < lower.size(); ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] == kInf || upper[i] == -kInf) {
      return false;
    }
  }
  return true;
}

// The message is built only on failure: validation runs in every solve, which must not
// allocate.
template <typename MakeMessage>
inline void require(bool condition, InputError error, MakeMessage&& make_message) {
  if (!condition) {
    throw InvalidInput(error, make_message());
  }
}

inline std::string size_text(Index rows, Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

// Plane rotation that maps (a, b) to (h, 0): [c s; -s c] [a; b] = [h; 0].
struct Givens {
  double c = 1;
  double s = 0;
  double h = 0;
};

// Scaled by max(|a|, |b|) so that a^2 + b^2 neither underflows (rows of 1e-170: h = 0 and a
// NaN in the factor) nor overflows; b = 0 is the identity.
inline Givens make_givens(double a, double b) {
  if (b == 0.0) {
    return {1.0, 0.0, a};
  }
  const double sum = a * a + b * b;
  double h = 0;
  if (sum > 1e-280 && sum < 1e280) {  // the common case: no scaling needed
    h = std::sqrt(sum);
  } else {
    const double scale = std::max(std::abs(a), std::abs(b));
    const double as = a / scale;
    const double bs = b / scale;
    h = scale * std::sqrt(as * as + bs * bs);
  }
  const double inv = 1.0 / h;
  return {a * inv, b * inv, h};
}

// Columns (i, j) of m become (c m_i + s m_j, c m_j - s m_i): m <- m G with G = [c -s; s c].
// (Eigen's applyOnTheRight with JacobiRotation(c, -s) computes exactly this, vectorised.)
inline void rotate_columns(Matrix& m, Index i, Index j, const Givens& g) {
  m.applyOnTheRight(i, j, Eigen::JacobiRotation<double>(g.c, -g.s));
}

// Row norms into `out`. The fast pass squares the entries; rows whose norm it leaves outside
// [1e-150, 1e150] (squares near underflow or overflow: a row of 1e-160 loses all its digits)
// are measured again with scaling.
inline void row_norms(const RowMatrix& a, Vector& out) {
  out = a.rowwise().norm();
  for (Index r = 0; r < a.rows(); ++r) {
    if (!(out[r] >= 1e-150 && out[r] <= 1e150)) {
      out[r] = a.row(r).stableNorm();
    }
  }
}

// NaN and inf survive multiplication by zero, finite numbers do not: one vectorised pass.
template <typename Derived>
inline bool all_finite(const Eigen::DenseBase<Derived>& m) {
  return (m.derived().array() * 0.0).sum() == 0.0;
}

}  // namespace plantar::qp::detail
