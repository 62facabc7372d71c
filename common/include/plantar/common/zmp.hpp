// Zero-moment point of a discrete pressure distribution (seed 003 §3.1), convex hull of a
// support polygon, and the signed stability margin of a point in it.
//
// A pressure field sampled on cells is passed as one weight per sample: pressure times cell
// area (= normal force) [N], or any quantity proportional to it. Pressures cannot pull, so a
// negative weight is an input error, not a value to average.
//   2-D (sagittal model):  p_x = sum x_i w_i / sum w_i
//   3-D (foot sole):       (p_x, p_y) = sum (x_i, y_i) w_i / sum w_i
// zmp_from_point_forces handles contact points at different heights (a deformed soft sole):
// the ZMP on the plane z = z0 is p_x = sum(x_i f_zi - (z_i - z0) f_xi) / sum f_zi (same for y).
// Spans are taken by const reference only to keep arm-none-eabi-g++'s -Wpsabi notes quiet.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include <Eigen/Core>

namespace plantar {

enum class ZmpStatus : std::uint8_t {
  kOk,
  kNoContact,         // total normal force <= min_total (foot in the air)
  kNegativePressure,  // a weight < 0
  kNonFinite,         // a non-finite position or weight
  kSizeMismatch,      // positions and weights of different lengths
};

template <typename T, int Dim>
struct ZmpResult {
  Eigen::Matrix<T, Dim, 1> zmp_m = Eigen::Matrix<T, Dim, 1>::Zero();
  T total_force_N{0};
  ZmpStatus status{ZmpStatus::kNoContact};
  bool ok() const { return status == ZmpStatus::kOk; }
};

namespace detail {

template <typename T, int Dim, typename PointAt>
ZmpResult<T, Dim> weighted_centre(std::size_t count, const std::span<const T>& weights,
                                  PointAt point_at, T min_total) {
  ZmpResult<T, Dim> out;
  if (weights.size() != count) {
    out.status = ZmpStatus::kSizeMismatch;
    return out;
  }
  Eigen::Matrix<T, Dim, 1> moment = Eigen::Matrix<T, Dim, 1>::Zero();
  T total = T(0);
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Matrix<T, Dim, 1> p = point_at(i);
    if (!p.allFinite() || !std::isfinite(weights[i])) {
      out.status = ZmpStatus::kNonFinite;
      return out;
    }
    if (weights[i] < T(0)) {
      out.status = ZmpStatus::kNegativePressure;
      return out;
    }
    moment += weights[i] * p;
    total += weights[i];
  }
  out.total_force_N = total;
  if (!(total > min_total)) {
    out.status = ZmpStatus::kNoContact;
    return out;
  }
  out.zmp_m = moment / total;
  out.status = ZmpStatus::kOk;
  return out;
}

}  // namespace detail

// 2-D: samples along the sagittal axis, positions_m[i] with weight weights[i].
template <typename T>
ZmpResult<T, 1> zmp_2d(const std::span<const T>& positions_m, const std::span<const T>& weights,
                       T min_total_N = T(0)) {
  return detail::weighted_centre<T, 1>(
      positions_m.size(), weights,
      [&](std::size_t i) { return Eigen::Matrix<T, 1, 1>(positions_m[i]); }, min_total_N);
}

// 3-D: samples on the sole (ground plane coordinates x, y).
template <typename T>
ZmpResult<T, 2> zmp_3d(const std::span<const Eigen::Matrix<T, 2, 1>>& positions_m,
                       const std::span<const T>& weights, T min_total_N = T(0)) {
  return detail::weighted_centre<T, 2>(
      positions_m.size(), weights, [&](std::size_t i) { return positions_m[i]; }, min_total_N);
}

// Point contact forces f_i at points p_i (3-D), ZMP on the ground plane z = ground_height_m.
// Requires sum f_z > min_total_N; negative normal forces are rejected as kNegativePressure.
template <typename T>
ZmpResult<T, 2> zmp_from_point_forces(const std::span<const Eigen::Matrix<T, 3, 1>>& points_m,
                                      const std::span<const Eigen::Matrix<T, 3, 1>>& forces_N,
                                      T ground_height_m = T(0), T min_total_N = T(0)) {
  ZmpResult<T, 2> out;
  if (points_m.size() != forces_N.size()) {
    out.status = ZmpStatus::kSizeMismatch;
    return out;
  }
  Eigen::Matrix<T, 2, 1> moment = Eigen::Matrix<T, 2, 1>::Zero();
  T total = T(0);
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const auto& p = points_m[i];
    const auto& f = forces_N[i];
    if (!p.allFinite() || !f.allFinite() || !std::isfinite(ground_height_m)) {
      out.status = ZmpStatus::kNonFinite;
      return out;
    }
    if (f.z() < T(0)) {
      out.status = ZmpStatus::kNegativePressure;
      return out;
    }
    const T lever = p.z() - ground_height_m;
    moment.x() += p.x() * f.z() - lever * f.x();
    moment.y() += p.y() * f.z() - lever * f.y();
    total += f.z();
  }
  out.total_force_N = total;
  if (!(total > min_total_N)) {
    out.status = ZmpStatus::kNoContact;
    return out;
  }
  out.zmp_m = moment / total;
  out.status = ZmpStatus::kOk;
  return out;
}

// ---- support polygon -------------------------------------------------------------------

// Convex polygon with at most Capacity vertices, counter-clockwise, no repeated or collinear
// vertices. count 1 or 2 is a degenerate polygon (a point or a segment).
template <typename T, int Capacity>
struct ConvexPolygon {
  std::array<Eigen::Matrix<T, 2, 1>, Capacity> vertices{};
  int count{0};
};

enum class HullStatus : std::uint8_t {
  kOk,
  kDegenerate,     // fewer than three non-collinear points: a point or a segment
  kEmpty,          // no points
  kTooManyPoints,  // more input points than Capacity
  kNonFinite,
};

namespace detail {

template <typename T>
T cross(const Eigen::Matrix<T, 2, 1>& o, const Eigen::Matrix<T, 2, 1>& a,
        const Eigen::Matrix<T, 2, 1>& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

template <typename T>
bool lex_less(const Eigen::Matrix<T, 2, 1>& a, const Eigen::Matrix<T, 2, 1>& b) {
  return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
}

// Distance from p to segment [a, b].
template <typename T>
T segment_distance(const Eigen::Matrix<T, 2, 1>& p, const Eigen::Matrix<T, 2, 1>& a,
                   const Eigen::Matrix<T, 2, 1>& b) {
  const Eigen::Matrix<T, 2, 1> ab = b - a;
  const T len2 = ab.squaredNorm();
  T u = len2 > T(0) ? (p - a).dot(ab) / len2 : T(0);
  u = u < T(0) ? T(0) : (u > T(1) ? T(1) : u);
  return (p - (a + u * ab)).norm();
}

}  // namespace detail

// Andrew's monotone chain. Insertion sort: support polygons have a handful of points, and it
// keeps the code small on the MCU.
template <typename T, int Capacity>
HullStatus convex_hull(const std::span<const Eigen::Matrix<T, 2, 1>>& points,
                       ConvexPolygon<T, Capacity>& hull) {
  using P = Eigen::Matrix<T, 2, 1>;
  constexpr auto kCapacity = static_cast<std::size_t>(Capacity);
  hull.count = 0;
  const std::size_t n = points.size();
  if (n == 0) {
    return HullStatus::kEmpty;
  }
  if (n > kCapacity) {
    return HullStatus::kTooManyPoints;
  }
  std::array<P, kCapacity> sorted{};
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) {
      return HullStatus::kNonFinite;
    }
    sorted[i] = points[i];
    for (std::size_t j = i; j > 0 && detail::lex_less<T>(sorted[j], sorted[j - 1]); --j) {
      const P tmp = sorted[j];
      sorted[j] = sorted[j - 1];
      sorted[j - 1] = tmp;
    }
  }
  // Lower then upper chain; popping while the turn is not strictly left drops collinear points.
  std::array<P, 2 * kCapacity> chain{};
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (k >= 2 && detail::cross<T>(chain[k - 2], chain[k - 1], sorted[i]) <= T(0)) {
      --k;
    }
    chain[k++] = sorted[i];
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = n - 1; i-- > 0;) {
    while (k >= lower && detail::cross<T>(chain[k - 2], chain[k - 1], sorted[i]) <= T(0)) {
      --k;
    }
    chain[k++] = sorted[i];
  }
  std::size_t m = k > 1 ? k - 1 : 1;  // the last point repeats the first
  if (m == 2 && chain[0] == chain[1]) {
    m = 1;  // all points identical
  }
  for (std::size_t i = 0; i < m; ++i) {
    hull.vertices[i] = chain[i];
  }
  hull.count = static_cast<int>(m);
  return m >= 3 ? HullStatus::kOk : HullStatus::kDegenerate;
}

template <typename T>
struct StabilityMargin {
  T margin_m{0};  // > 0 inside (distance to the nearest edge), < 0 outside, 0 on the boundary
  bool valid{false};
};

// Signed distance of p to the boundary of a convex CCW polygon (from convex_hull). A
// degenerate polygon (point or segment) has no interior: the margin is minus the distance.
template <typename T, int Capacity>
StabilityMargin<T> stability_margin(const ConvexPolygon<T, Capacity>& polygon,
                                    const Eigen::Matrix<T, 2, 1>& p) {
  StabilityMargin<T> out;
  if (polygon.count < 1 || polygon.count > Capacity || !p.allFinite()) {
    return out;
  }
  const int n = polygon.count;
  if (n == 1) {
    out.margin_m = -(p - polygon.vertices[0]).norm();
    out.valid = true;
    return out;
  }
  bool inside = n >= 3;
  T nearest = T(0);
  for (int i = 0; i < n; ++i) {
    const auto& a = polygon.vertices[static_cast<std::size_t>(i)];
    const auto& b = polygon.vertices[static_cast<std::size_t>((i + 1) % n)];
    const T d = detail::segment_distance<T>(p, a, b);
    nearest = (i == 0 || d < nearest) ? d : nearest;
    inside = inside && detail::cross<T>(a, b, p) >= T(0);
  }
  out.margin_m = inside ? nearest : -nearest;
  out.valid = std::isfinite(out.margin_m);
  return out;
}

}  // namespace plantar
