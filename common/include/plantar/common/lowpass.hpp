// Low-pass filters for sampled signals: first order (exact discretisation of 1/(τs + 1) for a
// sample-and-hold input) and a second-order biquad (bilinear transform with the cut-off
// pre-warped, RBJ cookbook form; Q = 1/√2 is Butterworth). Both reject non-finite input: the
// state and output are kept and update() returns false.
#pragma once

#include <cmath>

namespace plantar {

namespace lowpass_detail {
template <typename T>
inline constexpr T kTwoPi = T(6.283185307179586476925);

template <typename T>
bool valid_rates(T cutoff_Hz, T sample_rate_Hz) {
  return std::isfinite(cutoff_Hz) && std::isfinite(sample_rate_Hz) && cutoff_Hz > T(0) &&
         sample_rate_Hz > T(0) && cutoff_Hz < sample_rate_Hz / T(2);
}
}  // namespace lowpass_detail

// y_k = y_{k-1} + α (x_k - y_{k-1}),  α = 1 - exp(-2π f_c / f_s).
template <typename T>
class FirstOrderLowPass {
 public:
  // Cut-off must be in (0, f_s/2); returns false and keeps the old setting otherwise.
  bool configure(T cutoff_Hz, T sample_rate_Hz) {
    if (!lowpass_detail::valid_rates(cutoff_Hz, sample_rate_Hz)) {
      return false;
    }
    alpha_ = T(1) - std::exp(-lowpass_detail::kTwoPi<T> * cutoff_Hz / sample_rate_Hz);
    return true;
  }

  void reset(T value = T(0)) { y_ = std::isfinite(value) ? value : T(0); }

  bool update(T x) {
    if (!std::isfinite(x)) {
      return false;
    }
    y_ += alpha_ * (x - y_);
    return true;
  }

  T output() const { return y_; }
  T alpha() const { return alpha_; }

 private:
  T alpha_{1};  // unconfigured: pass-through
  T y_{0};
};

// Direct form II transposed biquad low-pass, unity DC gain, |H| = Q at the cut-off.
template <typename T>
class BiquadLowPass {
 public:
  bool configure(T cutoff_Hz, T sample_rate_Hz, T q = T(0.70710678118654752440)) {
    if (!lowpass_detail::valid_rates(cutoff_Hz, sample_rate_Hz) || !std::isfinite(q) ||
        !(q > T(0))) {
      return false;
    }
    const T w0 = lowpass_detail::kTwoPi<T> * cutoff_Hz / sample_rate_Hz;
    const T cos_w0 = std::cos(w0);
    const T alpha = std::sin(w0) / (T(2) * q);
    const T inv_a0 = T(1) / (T(1) + alpha);
    b0_ = T(0.5) * (T(1) - cos_w0) * inv_a0;
    b1_ = (T(1) - cos_w0) * inv_a0;
    b2_ = b0_;
    a1_ = -T(2) * cos_w0 * inv_a0;
    a2_ = (T(1) - alpha) * inv_a0;
    return true;
  }

  // State for a steady output equal to `value` (input held at `value`).
  void reset(T value = T(0)) {
    const T v = std::isfinite(value) ? value : T(0);
    z1_ = v * (T(1) - b0_);
    z2_ = v * (b2_ - a2_);
    y_ = v;
  }

  bool update(T x) {
    if (!std::isfinite(x)) {
      return false;
    }
    const T y = b0_ * x + z1_;
    z1_ = b1_ * x - a1_ * y + z2_;
    z2_ = b2_ * x - a2_ * y;
    y_ = y;
    return true;
  }

  T output() const { return y_; }

 private:
  T b0_{1}, b1_{0}, b2_{0}, a1_{0}, a2_{0};  // unconfigured: pass-through
  T z1_{0}, z2_{0};
  T y_{0};
};

}  // namespace plantar
