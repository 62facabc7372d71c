// Recursive least squares of seed 002 eq. 19-21 (information form) for f = theta^T s.
//
// For Kelvin-Voigt identification s = [z_m, z_dot_mps] and theta = [alpha_N_per_m,
// beta_Ns_per_m] (see kelvin_voigt.hpp for the sign convention). Each sample updates
//   (S S^T)_i = rho (S S^T)_{i-1} + s_i s_i^T,   (F S^T)_i = rho (F S^T)_{i-1} + f_i s_i^T,
// and the estimate solves (S S^T + lambda I) theta = (F S^T)^T (eq. 21). With rho = 1 and
// lambda = 0 this is exactly the batch least squares of eq. 17; rho < 1 forgets old data
// exponentially, lambda > 0 is ridge regularisation (it is added at solve time so it does not
// decay with the forgetting factor). The estimate is only replaced when the regularised
// information matrix is well conditioned (reciprocal condition number >= min_rcond);
// otherwise the previous estimate is kept and the status says why.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace plantar {

template <typename T>
struct RlsConfig {
  T forgetting_factor{1};  // rho in (0, 1]
  T regularization{0};     // lambda >= 0, same units as s^2
  // Smallest accepted reciprocal condition number of S S^T + lambda I.
  T min_rcond{T(1000) * std::numeric_limits<T>::epsilon()};
};

enum class RlsStatus : std::uint8_t {
  kNoData,          // nothing accumulated yet
  kOk,              // estimate updated from the latest sample
  kIllConditioned,  // data not exciting enough yet: estimate kept (or still absent)
  kRejectedSample,  // non-finite sample: ignored, state unchanged
  kInvalidConfig,   // rho outside (0, 1], lambda < 0 or non-finite: nothing accepted
};

template <typename T, int N = 2>
class RecursiveLeastSquares {
 public:
  using Vector = Eigen::Matrix<T, N, 1>;
  using Matrix = Eigen::Matrix<T, N, N>;

  explicit RecursiveLeastSquares(const RlsConfig<T>& config = RlsConfig<T>{}) : config_(config) {
    reset();
  }

  void reset() {
    information_.setZero();
    cross_.setZero();
    estimate_.setZero();
    has_estimate_ = false;
    samples_ = 0;
    rcond_ = T(0);
    status_ = config_valid() ? RlsStatus::kNoData : RlsStatus::kInvalidConfig;
  }

  // Adds one sample (regressor s, measured output f) and re-solves. Returns true when the
  // estimate was updated from it.
  bool add_sample(const Vector& s, T f) {
    if (!config_valid()) {
      status_ = RlsStatus::kInvalidConfig;
      return false;
    }
    if (!s.allFinite() || !std::isfinite(f)) {
      status_ = RlsStatus::kRejectedSample;
      return false;
    }
    information_ = config_.forgetting_factor * information_ + s * s.transpose();
    cross_ = config_.forgetting_factor * cross_ + f * s;
    ++samples_;
    return solve();
  }

  // theta (for Kelvin-Voigt: [alpha, beta]); zero until has_estimate().
  const Vector& estimate() const { return estimate_; }
  bool has_estimate() const { return has_estimate_; }
  T predict(const Vector& s) const { return estimate_.dot(s); }

  RlsStatus status() const { return status_; }
  T rcond() const { return rcond_; }  // of the last solve attempt
  std::uint32_t samples() const { return samples_; }
  const Matrix& information() const { return information_; }  // (S S^T)_i
  const Vector& cross() const { return cross_; }              // (F S^T)_i^T

 private:
  bool config_valid() const {
    const T rho = config_.forgetting_factor;
    const T lambda = config_.regularization;
    return std::isfinite(rho) && rho > T(0) && rho <= T(1) && std::isfinite(lambda) &&
           lambda >= T(0);
  }

  // Eigen's rcond() estimate skips zero pivots (it would call a rank-one matrix well
  // conditioned), so a non-positive pivot means singular, and the pivot ratio (an upper bound
  // on the true rcond of an SPD matrix) caps the estimate.
  static T reciprocal_condition(const Eigen::LDLT<Matrix>& ldlt) {
    if (ldlt.info() != Eigen::Success) {
      return T(0);
    }
    const T min_pivot = ldlt.vectorD().minCoeff();
    const T max_pivot = ldlt.vectorD().maxCoeff();
    if (!(min_pivot > T(0)) || !std::isfinite(max_pivot)) {
      return T(0);
    }
    const T estimate = ldlt.rcond();
    const T pivot_ratio = min_pivot / max_pivot;
    return estimate < pivot_ratio ? estimate : pivot_ratio;
  }

  bool solve() {
    const Matrix regularised = information_ + config_.regularization * Matrix::Identity();
    const Eigen::LDLT<Matrix> ldlt(regularised);
    rcond_ = reciprocal_condition(ldlt);
    if (!(rcond_ >= config_.min_rcond)) {  // also false for NaN
      status_ = RlsStatus::kIllConditioned;
      return false;
    }
    const Vector theta = ldlt.solve(cross_);
    if (!theta.allFinite()) {
      status_ = RlsStatus::kIllConditioned;
      return false;
    }
    estimate_ = theta;
    has_estimate_ = true;
    status_ = RlsStatus::kOk;
    return true;
  }

  RlsConfig<T> config_;
  Matrix information_;
  Vector cross_;
  Vector estimate_;
  bool has_estimate_{false};
  std::uint32_t samples_{0};
  T rcond_{0};
  RlsStatus status_{RlsStatus::kNoData};
};

// Kelvin-Voigt identification: regressor [z_m, z_dot_mps], estimate [alpha, beta].
template <typename T>
using KelvinVoigtRls = RecursiveLeastSquares<T, 2>;

}  // namespace plantar
