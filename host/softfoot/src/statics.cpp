#include "plantar/softfoot/statics.hpp"

#include <cmath>

namespace plantar::softfoot {
namespace {

// Writes the balance rows of one body as the system is filled.
class BodyRows {
 public:
  BodyRows(StaticsSystem& sys, const Placements& placed,
           const std::array<Vec2, kBodyCount>& references, double length_scale_m)
      : sys_(sys), inv_length_(1.0 / length_scale_m) {
    for (int b = 0; b < kBodyCount; ++b) {
      refs_[b] = placed[b](references[b]);
    }
  }

  // Unknown `column` times the force `per_unit` (applied at world point `at`) acts on `body`.
  void force(int body, int column, const Vec2& at, const Vec2& per_unit) {
    sys_.a(row(body, 0), column) += per_unit.x();
    sys_.a(row(body, 1), column) += per_unit.y();
    sys_.a(row(body, 2), column) += cross(at - refs_[body], per_unit) * inv_length_;
  }

  // A known torque on `body`: moves to the right-hand side.
  void known_torque(int body, double torque_Nm) { sys_.b(row(body, 2)) -= torque_Nm * inv_length_; }

 private:
  // Row k (0 Fx, 1 Fy, 2 moment) of a body's balance.
  static Eigen::Index row(int body, int k) { return Eigen::Index{3} * body + k; }

  StaticsSystem& sys_;
  std::array<Vec2, kBodyCount> refs_{};  // world positions of the moment references
  double inv_length_;
};

// An internal force at `at`: + on body_b, - on body_a; the joint's spring torque tau = dU/dθ
// acts -tau on body_b and +tau on body_a.
void joint(BodyRows& rows, int body_a, int body_b, int first_column, const Vec2& at,
           double tau_Nm) {
  for (int axis = 0; axis < 2; ++axis) {
    const Vec2 unit = axis == 0 ? Vec2::UnitX() : Vec2::UnitY();
    rows.force(body_b, first_column + axis, at, unit);
    rows.force(body_a, first_column + axis, at, -unit);
  }
  rows.known_torque(body_b, -tau_Nm);
  rows.known_torque(body_a, tau_Nm);
}

}  // namespace

std::array<Vec2, kBodyCount> moment_references(const SoftFootModel& model) {
  std::array<Vec2, kBodyCount> sum{};
  std::array<int, kBodyCount> count{};
  sum.fill(Vec2::Zero());
  const auto add = [&](int body, const Vec2& p) {
    sum[body] += p;
    ++count[body];
  };
  for (const Pin& pin : model.pins) {
    add(pin.body_a, pin.point_m);
    add(pin.body_b, pin.point_m);
  }
  for (const RollingPair& pair : model.pairs) {
    add(pair.body_a, pair.centre_a_m);
    add(pair.body_b, pair.centre_b_m);
  }
  for (const Pad& pad : model.pads) {
    add(pad.body, pad.centre_m);
  }
  for (const RoutePoint& rp : model.tendon_route) {
    add(rp.body, rp.point_m);
  }
  for (int b = 0; b < kBodyCount; ++b) {
    sum[b] /= std::max(1, count[b]);
  }
  return sum;
}

void assemble_statics(const SoftFootModel& model, const Poses& poses,
                      const std::array<Vec2, kBodyCount>& references, double length_scale_m,
                      StaticsSystem& out) {
  out.a.setZero();
  out.b.setZero();
  const Placements placed = placements(poses);
  BodyRows rows(out, placed, references, length_scale_m);
  for (int k = 0; k < kPadCount; ++k) {
    const Pad& pad = model.pads[k];
    rows.force(pad.body, k, placed[pad.body](pad.centre_m), Vec2::UnitY());
  }
  const TendonGeometry tendon = tendon_geometry(model, placed);
  for (int k = 0; k < kRoutePointCount; ++k) {
    rows.force(model.tendon_route[k].body, kTendonUnknown, tendon.points_m[k],
               tendon.unit_force[k]);
  }
  const Vec2 ankle = placed[model.load_body](model.load_point_m);
  rows.force(model.load_body, kLoadUnknown, ankle, -Vec2::UnitY());
  rows.force(model.load_body, kGuideUnknown, ankle, Vec2::UnitX());
  rows.known_torque(model.load_body, -leg_ankle_torque_Nm(model, poses[model.load_body].angle_rad));
  for (int i = 0; i < kPinCount; ++i) {
    const Pin& pin = model.pins[i];
    joint(rows, pin.body_a, pin.body_b, kFirstPinUnknown + 2 * i, placed[pin.body_b](pin.point_m),
          pin_spring_torque_Nm(pin, relative_angle_rad(poses, pin.body_a, pin.body_b)));
  }
  for (int i = 0; i < kPairCount; ++i) {
    const RollingPair& pair = model.pairs[i];
    joint(rows, pair.body_a, pair.body_b, kFirstPairUnknown + 2 * i,
          pair_contact_point(pair, poses, placed),
          pair_spring_torque_Nm(pair, relative_angle_rad(poses, pair.body_a, pair.body_b)));
  }
}

bool StaticsLu::factor(const StaticsMatrix& a) {
  constexpr int n = kUnknownCount;
  lu_ = a;
  rcond_ = 0;
  for (int i = 0; i < n; ++i) {
    perm_[i] = i;
  }
  const double norm1 = a.cwiseAbs().colwise().sum().maxCoeff();
  std::array<int, n> nonzero{};
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i) {
      if (std::abs(lu_(i, k)) > std::abs(lu_(p, k))) {
        p = i;
      }
    }
    if (!(std::abs(lu_(p, k)) > 0) || !std::isfinite(lu_(p, k))) {
      return false;
    }
    if (p != k) {
      lu_.row(k).swap(lu_.row(p));
      std::swap(perm_[k], perm_[p]);
    }
    int count = 0;
    for (int j = k + 1; j < n; ++j) {
      if (lu_(k, j) != 0.0) {
        nonzero[count++] = j;
      }
    }
    const double inv_pivot = 1.0 / lu_(k, k);
    for (int i = k + 1; i < n; ++i) {
      if (lu_(i, k) == 0.0) {
        continue;
      }
      const double l = lu_(i, k) * inv_pivot;
      lu_(i, k) = l;
      for (int t = 0; t < count; ++t) {
        lu_(i, nonzero[t]) -= l * lu_(k, nonzero[t]);
      }
    }
  }
  compress();
  const double inverse_norm1 = estimate_inverse_norm1();
  rcond_ = norm1 > 0 && std::isfinite(inverse_norm1) ? 1.0 / (norm1 * inverse_norm1) : 0.0;
  return true;
}

void StaticsLu::compress() {
  constexpr int n = kUnknownCount;
  int nl = 0, nu = 0;
  for (int i = 0; i < n; ++i) {
    lower_.start[i] = nl;
    upper_.start[i] = nu;
    const double* row = lu_.row(i).data();
    for (int j = 0; j < i; ++j) {
      if (row[j] != 0.0) {
        lower_.column[nl] = j;
        lower_.value[nl++] = row[j];
      }
    }
    for (int j = i + 1; j < n; ++j) {
      if (row[j] != 0.0) {
        upper_.column[nu] = j;
        upper_.value[nu++] = row[j];
      }
    }
    inv_diagonal_[i] = 1.0 / row[i];
  }
  lower_.start[n] = nl;
  upper_.start[n] = nu;
}

StaticsVector StaticsLu::solve(const StaticsVector& b) const {
  constexpr int n = kUnknownCount;
  StaticsVector x;
  for (int i = 0; i < n; ++i) {  // L y = P b
    double s = b(perm_[i]);
    for (int e = lower_.start[i]; e < lower_.start[i + 1]; ++e) {
      s -= lower_.value[e] * x(lower_.column[e]);
    }
    x(i) = s;
  }
  for (int i = n - 1; i >= 0; --i) {  // U x = y
    double s = x(i);
    for (int e = upper_.start[i]; e < upper_.start[i + 1]; ++e) {
      s -= upper_.value[e] * x(upper_.column[e]);
    }
    x(i) = s * inv_diagonal_[i];
  }
  return x;
}

// Aᵀ x = b with P A = L U: Uᵀ w = b, Lᵀ v = w, x = Pᵀ v, each by pushing a solved entry into the
// entries it feeds (rows of U and L are columns of Uᵀ and Lᵀ).
StaticsVector StaticsLu::solve_transposed(const StaticsVector& b) const {
  constexpr int n = kUnknownCount;
  StaticsVector w = b;
  for (int i = 0; i < n; ++i) {
    w(i) *= inv_diagonal_[i];
    for (int e = upper_.start[i]; e < upper_.start[i + 1]; ++e) {
      w(upper_.column[e]) -= upper_.value[e] * w(i);
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    for (int e = lower_.start[i]; e < lower_.start[i + 1]; ++e) {
      w(lower_.column[e]) -= lower_.value[e] * w(i);
    }
  }
  StaticsVector x;
  for (int i = 0; i < n; ++i) {
    x(perm_[i]) = w(i);
  }
  return x;
}

// Hager's estimate of ||A⁻¹||₁: the largest column sum is sought by ascent from the uniform vector.
double StaticsLu::estimate_inverse_norm1() const {
  constexpr int n = kUnknownCount;
  constexpr int kMaxIterations = 5;
  StaticsVector x = StaticsVector::Constant(1.0 / n);
  double estimate = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    const StaticsVector y = solve(x);
    estimate = y.cwiseAbs().sum();
    const StaticsVector sign = y.unaryExpr([](double v) { return v >= 0 ? 1.0 : -1.0; });
    const StaticsVector z = solve_transposed(sign);
    int j = 0;
    const double zmax = z.cwiseAbs().maxCoeff(&j);
    if (it > 0 && zmax <= z.dot(x)) {
      break;
    }
    x.setZero();
    x(j) = 1.0;
  }
  return estimate;
}

}  // namespace plantar::softfoot
