#include "plantar/softfoot/estimator.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/QR>

namespace plantar::softfoot {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  return std::remainder(a, 2.0 * kPi);
}

bool finite(const Quaterniond& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

}  // namespace

const char* status_name(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::kValid:
      return "valid";
    case EstimateStatus::kImuMissing:
      return "imu missing";
    case EstimateStatus::kImuInvalid:
      return "imu invalid";
    case EstimateStatus::kImuOutOfPlane:
      return "imu out of plane";
    case EstimateStatus::kClosureFailed:
      return "closure failed";
    case EstimateStatus::kIllConditioned:
      return "ill-conditioned";
    case EstimateStatus::kNonFinite:
      return "non-finite";
  }
  return "unknown";
}

// The loop as a sum of rotated design vectors: the metacarpus's fascia centre reached along the
// arch (h pin -> p -> a -> m) minus the same point reached along the fascia (h -> f1 .. f6 ->
// pair f6-m), which is closure_residual().
SoftFootEstimator::SoftFootEstimator(const SoftFootModel& model,
                                     const SoftFootEstimatorSettings& settings)
    : model_(model), settings_(settings), references_(moment_references(model)) {
  for (const ImuMount& imu : model_.imus) {
    imus_per_body_[imu.body] += 1;
  }
  for (int b = 0; b < kBodyCount; ++b) {
    if (imus_per_body_[b] == 0) {
      throw std::invalid_argument(std::string("SoftFootEstimator: body ") + kBodyNames[b] +
                                  " carries no IMU");
    }
  }
  if (!(settings_.min_rcond > 0) || !(settings_.length_scale_m > 0) ||
      settings_.closure_iterations < 1) {
    throw std::invalid_argument("SoftFootEstimator: unusable settings");
  }
  int n = 0;
  const auto rigid = [&](int body, const Vec2& from, const Vec2& to, double sign) {
    loop_[n++] = {to - from, {body, body}, {1.0, 0.0}, sign};
  };
  const Vec2 met_centre = model_.pairs[kClosingPair].centre_b_m;
  rigid(kHeelArc, model_.pins[0].point_m, model_.pins[1].point_m, 1.0);
  rigid(kFrontArch, model_.pins[1].point_m, model_.pins[2].point_m, 1.0);
  rigid(kMetacarpus, model_.pins[2].point_m, met_centre, 1.0);
  Vec2 entry = model_.pins[0].point_m;
  for (int i = 0; i <= kClosingPair; ++i) {
    const RollingPair& pair = model_.pairs[i];
    rigid(pair.body_a, entry, pair.centre_a_m, -1.0);
    loop_[n++] = {2.0 * pair.radius_m * direction(pair.design_direction_rad),
                  {pair.body_a, pair.body_b},
                  {0.5, 0.5},
                  -1.0};
    entry = pair.centre_b_m;
  }
}

bool SoftFootEstimator::body_angles(const ImuFrame& frame, BodyAngles& out, EstimateStatus& status,
                                    int& bad_imu) const {
  BodyAngles sum{};
  std::array<int, kBodyCount> count{};
  for (int i = 0; i < kImuCount; ++i) {
    const Quaterniond& q = frame.orientation[i];
    bad_imu = i;
    if (!frame.valid[i]) {
      status = EstimateStatus::kImuMissing;
      return false;
    }
    if (!finite(q) || std::abs(q.norm() - 1.0) > settings_.max_quaternion_norm_error) {
      status = EstimateStatus::kImuInvalid;
      return false;
    }
    const ImuPlaneAngle a = imu_sagittal_angle(q.normalized());
    if (!(a.in_plane_norm >= settings_.min_in_plane_norm)) {
      status = EstimateStatus::kImuOutOfPlane;
      return false;
    }
    const int body = model_.imus[i].body;
    const double angle = a.angle_rad - model_.imus[i].mounting_angle_rad - offsets_[i];
    // Average around the running mean of the body, so that ±π never splits a mean.
    const double unwrapped =
        count[body] == 0 ? angle : sum[body] / count[body] + wrap(angle - sum[body] / count[body]);
    sum[body] += unwrapped;
    ++count[body];
  }
  for (int b = 0; b < kBodyCount; ++b) {
    out[b] = wrap(sum[b] / count[b]);
  }
  bad_imu = -1;
  return true;
}

// Gauss-Newton projection of the measured angles onto c(Θ) = 0 (see the header).
bool SoftFootEstimator::refine(BodyAngles& angles, double& correction) const {
  const BodyAngles measured = angles;
  for (int it = 0; it < settings_.closure_iterations; ++it) {
    Vec2 c = Vec2::Zero();
    Eigen::Matrix<double, 2, kBodyCount> jac = Eigen::Matrix<double, 2, kBodyCount>::Zero();
    for (const LoopTerm& t : loop_) {
      const double th = t.weight[0] * angles[t.body[0]] + t.weight[1] * angles[t.body[1]];
      const Vec2 v = t.sign * rotate(th, t.design);
      c += v;
      for (int k = 0; k < 2; ++k) {
        jac.col(t.body[k]) += t.weight[k] * perp(v);
      }
    }
    if (c.norm() <= settings_.closure_tolerance_m) {
      correction = 0;
      for (int b = 0; b < kBodyCount; ++b) {
        correction = std::max(correction, std::abs(angles[b] - measured[b]));
      }
      return correction <= settings_.max_closure_correction_rad;
    }
    // Θ = Θ* - W⁻¹Jᵀ (J W⁻¹ Jᵀ)⁻¹ [c + J (Θ* - Θ)]
    Eigen::Matrix<double, kBodyCount, 1> delta, winv;
    for (int b = 0; b < kBodyCount; ++b) {
      delta(b) = measured[b] - angles[b];
      winv(b) = 1.0 / imus_per_body_[b];
    }
    const Eigen::Matrix<double, 2, kBodyCount> jw = jac * winv.asDiagonal();
    const Eigen::Matrix2d s = jw * jac.transpose();
    if (!(std::abs(s.determinant()) > 1e-30)) {
      return false;
    }
    const Eigen::Vector2d mult = s.inverse() * (c + jac * delta);
    const Eigen::Matrix<double, kBodyCount, 1> step = jw.transpose() * mult;
    for (int b = 0; b < kBodyCount; ++b) {
      angles[b] = measured[b] - step(b);
      if (!std::isfinite(angles[b])) {
        return false;
      }
    }
  }
  return false;
}

SoftFootEstimate SoftFootEstimator::invalid(EstimateStatus status, int bad_imu, double time_s) {
  SoftFootEstimate e;
  e.valid = false;
  e.status = status;
  e.bad_imu = bad_imu;
  e.has_forces = has_last_;
  e.forces = last_;
  e.age_s = has_last_ ? time_s - last_time_s_ : 0.0;
  e.samples_since_valid = ++since_valid_;
  return e;
}

void SoftFootEstimator::fill_outputs(const StaticsVector& f, const BodyAngles& angles,
                                     const Poses& poses, SoftFootForces& out) const {
  for (int k = 0; k < kPadCount; ++k) {
    out.contact_N[k] = f(k);
  }
  out.tendon_N = f(kTendonUnknown);
  out.load_N = f(kLoadUnknown);
  out.guide_x_N = f(kGuideUnknown);
  for (int i = 0; i < kPinCount; ++i) {
    out.pin_N[i] = {f(kFirstPinUnknown + 2 * i), f(kFirstPinUnknown + 2 * i + 1)};
  }
  for (int i = 0; i < kPairCount; ++i) {
    out.pair_N[i] = {f(kFirstPairUnknown + 2 * i), f(kFirstPairUnknown + 2 * i + 1)};
  }
  // Seed 001 §V-A: the phalanx whose force is the largest is where the obstacle is.
  int best = kFirstFasciaPad;
  double fascia_sum = 0, fascia_moment = 0, sum = 0, moment = 0;
  const Placements placed = placements(poses);
  for (int k = 0; k < kPadCount; ++k) {
    const double x = placed[model_.pads[k].body](model_.pads[k].centre_m).x();
    const double force = std::max(0.0, f(k));
    sum += force;
    moment += force * x;
    if (k >= kFirstFasciaPad && k < kFirstFasciaPad + kFasciaPhalanges) {
      fascia_sum += force;
      fascia_moment += force * x;
      if (f(k) > f(best)) {
        best = k;
      }
    }
  }
  out.contact_phalanx = best - kFirstFasciaPad + 1;
  out.fascia_cop_x_m = fascia_sum > 0 ? fascia_moment / fascia_sum : 0.0;
  out.cop_x_m = sum > 0 ? moment / sum : 0.0;
  out.angles_rad = angles;
  out.poses = poses;
}

bool SoftFootEstimator::prepare(const ImuFrame& frame, BodyAngles& angles, Poses& poses,
                                double& correction, SoftFootEstimate& out) {
  EstimateStatus status = EstimateStatus::kValid;
  int bad_imu = -1;
  if (!body_angles(frame, angles, status, bad_imu)) {
    out = invalid(status, bad_imu, frame.time_s);
    return false;
  }
  if (!refine(angles, correction)) {
    out = invalid(EstimateStatus::kClosureFailed, -1, frame.time_s);
    return false;
  }
  poses = poses_from_angles(model_, angles);
  assemble_statics(model_, poses, references_, settings_.length_scale_m, system_);
  return true;
}

SoftFootEstimate SoftFootEstimator::accept(const StaticsVector& f, const BodyAngles& angles,
                                           const Poses& poses, double rcond, double correction,
                                           double time_s) {
  if (!f.allFinite()) {
    return invalid(EstimateStatus::kNonFinite, -1, time_s);
  }
  SoftFootEstimate e;
  e.valid = true;
  e.status = EstimateStatus::kValid;
  e.has_forces = true;
  fill_outputs(f, angles, poses, e.forces);
  e.rcond = rcond;
  e.closure_correction_rad = correction;
  last_ = e.forces;
  has_last_ = true;
  last_time_s_ = time_s;
  since_valid_ = 0;
  return e;
}

SoftFootEstimate SoftFootEstimator::estimate(const ImuFrame& frame) {
  return solve(frame, false, 0.0);
}

SoftFootEstimate SoftFootEstimator::estimate_with_known_load(const ImuFrame& frame,
                                                             double load_N) {
  if (!std::isfinite(load_N)) {
    return invalid(EstimateStatus::kNonFinite, -1, frame.time_s);
  }
  return solve(frame, true, load_N);
}

SoftFootEstimate SoftFootEstimator::solve(const ImuFrame& frame, bool load_known, double load_N) {
  BodyAngles angles{};
  Poses poses{};
  double correction = 0;
  SoftFootEstimate e;
  if (!prepare(frame, angles, poses, correction, e)) {
    return e;
  }
  if (!load_known) {
    const bool factored = lu_.factor(system_.a);
    const double rcond = lu_.rcond();
    if (!factored || !(rcond >= settings_.min_rcond)) {
      e = invalid(EstimateStatus::kIllConditioned, -1, frame.time_s);
      e.rcond = std::isfinite(rcond) ? rcond : 0.0;
      e.closure_correction_rad = correction;
      return e;
    }
    return accept(lu_.solve(system_.b), angles, poses, rcond, correction, frame.time_s);
  }
  // W moves to the right-hand side; the other 35 unknowns by least squares.
  constexpr int n = kUnknownCount - 1;
  Eigen::Matrix<double, kUnknownCount, n> a;
  a << system_.a.leftCols<kLoadUnknown>(), system_.a.rightCols<n - kLoadUnknown>();
  const StaticsVector b = system_.b - system_.a.col(kLoadUnknown) * load_N;
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, kUnknownCount, n>> qr(a);
  const auto r_diag = qr.matrixR().diagonal().cwiseAbs();
  const double rcond = r_diag.maxCoeff() > 0 ? r_diag.minCoeff() / r_diag.maxCoeff() : 0.0;
  if (!(rcond >= settings_.min_rcond)) {
    e = invalid(EstimateStatus::kIllConditioned, -1, frame.time_s);
    e.rcond = std::isfinite(rcond) ? rcond : 0.0;
    e.closure_correction_rad = correction;
    return e;
  }
  const Eigen::Matrix<double, n, 1> x = qr.solve(b);
  StaticsVector f;
  f << x.head<kLoadUnknown>(), load_N, x.tail<n - kLoadUnknown>();
  e = accept(f, angles, poses, rcond, correction, frame.time_s);
  e.load_residual_N = (a * x - b).norm();
  return e;
}

}  // namespace plantar::softfoot
