// Bezier curves of order n with derivatives, and the 6th-order swing-foot curve of seed 003 §3.2.
//
// B(u) = sum_k C(n,k) (1-u)^(n-k) u^k P_k for u in [0, 1]. Evaluation is de Casteljau's
// algorithm (convex combinations only: stable in float). The r-th derivative is n!/(n-r)!
// times the order-(n-r) curve of r-th forward differences of the control points, which for
// r = 1, 2 is seed 003's v(t) and a(t). Time-parameterised use (duration T_s) divides the
// u-derivatives by T_s^r.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace plantar {

template <typename T, int Order, int Dim>
class BezierCurve {
  static_assert(Order >= 1, "a Bezier curve needs at least two control points");

 public:
  using Point = Eigen::Matrix<T, Dim, 1>;
  using ControlPoints = Eigen::Matrix<T, Dim, Order + 1>;

  BezierCurve() : control_(ControlPoints::Zero()) {}
  explicit BezierCurve(const ControlPoints& control) : control_(control) {}

  static constexpr int order() { return Order; }
  const ControlPoints& control_points() const { return control_; }
  void set_control_point(int k, const Point& p) { control_.col(k) = p; }

  Point position(T u) const { return derivative(u, 0); }

  // r-th derivative with respect to u (r = 0 is the position; r > Order gives zero).
  Point derivative(T u, int r) const {
    if (r > Order) {
      return Point::Zero();
    }
    ControlPoints work = control_;
    T factor = T(1);
    for (int level = 0; level < r; ++level) {  // forward differences, n (n-1) ... factor
      const int points = Order - level;        // differences produced at this level
      for (int k = 0; k < points; ++k) {
        work.col(k) = work.col(k + 1) - work.col(k);
      }
      factor *= static_cast<T>(points);
    }
    return factor * de_casteljau(work, Order - r, u);
  }

  bool is_finite() const { return control_.allFinite(); }

 private:
  // Evaluates the curve of the first degree + 1 columns of pts (destroys pts).
  static Point de_casteljau(ControlPoints& pts, int degree, T u) {
    const T v = T(1) - u;
    for (int level = degree; level > 0; --level) {
      for (int k = 0; k < level; ++k) {
        pts.col(k) = v * pts.col(k) + u * pts.col(k + 1);
      }
    }
    return pts.col(0);
  }

  ControlPoints control_;
};

template <typename T, int Dim>
struct TrajectorySample {
  Eigen::Matrix<T, Dim, 1> position_m;
  Eigen::Matrix<T, Dim, 1> velocity_mps;
  Eigen::Matrix<T, Dim, 1> acceleration_mps2;
  bool valid;  // false: trajectory not configured or non-finite time (then at the start, at rest)
};

// Swing-foot trajectory of seed 003 §3.2: a 6th-order Bezier in 3-D with P0 = P1 = P2 = start
// and P4 = P5 = P6 = end (zero velocity and acceleration at lift-off and touch-down), and P3
// above the midpoint. With start and end at the same height the apex is reached at u = 1/2,
// where only the P3 term (weight C(6,3)/2^6 = 20/64) carries height, so P3 is raised by
// H * 64/20 to put the apex exactly H above the ground.
template <typename T>
class SwingBezier6 {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  SwingBezier6() = default;

  // Returns false (and keeps the previous curve) for a non-positive or non-finite duration,
  // or non-finite points or height.
  bool configure(const Vec3& start_m, const Vec3& end_m, T step_height_m, T duration_s) {
    if (!start_m.allFinite() || !end_m.allFinite() || !std::isfinite(step_height_m) ||
        !std::isfinite(duration_s) || !(duration_s > T(0))) {
      return false;
    }
    Vec3 apex = T(0.5) * (start_m + end_m);
    apex.z() += step_height_m * (T(64) / T(20));
    for (int k = 0; k <= 2; ++k) {
      curve_.set_control_point(k, start_m);
      curve_.set_control_point(6 - k, end_m);
    }
    curve_.set_control_point(3, apex);
    duration_s_ = duration_s;
    valid_ = true;
    return true;
  }

  bool valid() const { return valid_; }
  T duration_s() const { return duration_s_; }
  const BezierCurve<T, 6, 3>& curve() const { return curve_; }

  // Sample at time t_s from lift-off, clamped to [0, duration] (before: at start, after: at
  // rest at the end point, since both ends have zero velocity and acceleration).
  TrajectorySample<T, 3> sample(T t_s) const {
    TrajectorySample<T, 3> out{curve_.control_points().col(0), Vec3::Zero(), Vec3::Zero(), false};
    if (!valid_ || !std::isfinite(t_s)) {
      return out;
    }
    T u = t_s / duration_s_;
    u = u < T(0) ? T(0) : (u > T(1) ? T(1) : u);
    const T inv_t = T(1) / duration_s_;
    out.position_m = curve_.position(u);
    out.velocity_mps = curve_.derivative(u, 1) * inv_t;
    out.acceleration_mps2 = curve_.derivative(u, 2) * (inv_t * inv_t);
    out.valid = true;
    return out;
  }

 private:
  BezierCurve<T, 6, 3> curve_;
  T duration_s_{1};
  bool valid_{false};
};

}  // namespace plantar
