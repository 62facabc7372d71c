#include "plantar/sole/pose.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "plantar/common/zmp.hpp"
#include "plantar/sole/errors.hpp"

namespace plantar::sole {
namespace {

FootPose to_pose(const Eigen::Matrix<double, 6, 1>& x) {
  FootPose p;
  p.origin_m = x.head<3>();
  p.orientation = {x(3), x(4), x(5)};
  return p;
}

[[noreturn]] void fail(PoseErrorKind kind, const std::string& what) {
  throw PoseError(kind, std::string("sole pose: ") + what);
}

std::string str(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// Tributary area of each contact node: a third of every bottom face it is a corner of.
std::vector<double> node_areas(const CondensedSole& sole) {
  std::map<int, std::size_t> index;
  for (std::size_t a = 0; a < sole.contact_count(); ++a) {
    index[sole.contact_nodes()[a]] = a;
  }
  std::vector<double> area(sole.contact_count(), 0.0);
  const auto& x = sole.mesh().nodes_m;
  for (const auto& f : bottom_faces(sole.mesh())) {
    const auto& a = x[static_cast<std::size_t>(f.corners[0])];
    const auto& b = x[static_cast<std::size_t>(f.corners[1])];
    const auto& c = x[static_cast<std::size_t>(f.corners[2])];
    const double third = 0.5 * (b - a).cross(c - a).norm() / 3.0;
    for (const int n : f.corners) {
      area[index.at(n)] += third;
    }
  }
  return area;
}

// Boundary-edge nodes of the bottom surface (its convex hull is the footprint).
std::vector<Eigen::Vector2d> bottom_rim(const CondensedSole& sole) {
  std::map<std::pair<int, int>, int> edge_use;
  for (const auto& f : bottom_faces(sole.mesh())) {
    for (int k = 0; k < 3; ++k) {
      const int a = f.corners[static_cast<std::size_t>(k)];
      const int b = f.corners[static_cast<std::size_t>((k + 1) % 3)];
      ++edge_use[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::vector<int> rim;
  for (const auto& [edge, uses] : edge_use) {
    if (uses == 1) {
      rim.insert(rim.end(), {edge.first, edge.second});
    }
  }
  std::sort(rim.begin(), rim.end());
  rim.erase(std::unique(rim.begin(), rim.end()), rim.end());
  std::vector<Eigen::Vector2d> points;
  points.reserve(rim.size());
  for (const int n : rim) {
    points.emplace_back(sole.mesh().nodes_m[static_cast<std::size_t>(n)].head<2>());
  }
  return points;
}

}  // namespace

PoseEstimator::PoseEstimator(const CondensedSole& sole, double friction_coefficient,
                             const Eigen::Vector3d& ankle_in_sole_m, PoseOptions pose_options,
                             ContactOptions contact_options)
    : sole_(sole),
      solver_(sole, contact_options),
      mu_(friction_coefficient),
      ankle_in_sole_m_(ankle_in_sole_m),
      options_(pose_options) {
  if (!std::isfinite(mu_) || mu_ < 0 || !ankle_in_sole_m.allFinite()) {
    fail(PoseErrorKind::kInvalidTarget, "friction coefficient must be >= 0, ankle finite");
  }
  node_area_m2_ = node_areas(sole);
  auto hull = std::make_shared<Footprint>();
  const auto rim = bottom_rim(sole);
  if (convex_hull<double, kFootprintCapacity>(rim, *hull) != HullStatus::kOk) {
    throw SoleError("sole pose: the bottom surface has no proper footprint polygon (or more than " +
                    std::to_string(kFootprintCapacity) + " rim nodes)");
  }
  footprint_ = std::move(hull);
  double lo = 1e300, hi = -1e300;
  for (const auto& p : sole.mesh().nodes_m) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  thickness_m_ = hi - lo;
  // Force per metre of uniform vertical push of the glued, stuck sole: 1_z^T K_S 1_z.
  const auto& k = sole.surface_stiffness();
  for (Eigen::Index i = 2; i < k.rows(); i += 3) {
    for (Eigen::Index j = 2; j < k.cols(); j += 3) {
      bonded_stiffness_N_per_m_ += k(i, j);
    }
  }
  capacity_N_ = options_.max_compression_ratio * thickness_m_ * bonded_stiffness_N_per_m_;
}

void PoseEstimator::begin_stance(const Eigen::Vector2d& origin_ini_m, double yaw_ini_rad) {
  if (!origin_ini_m.allFinite() || !std::isfinite(yaw_ini_rad)) {
    fail(PoseErrorKind::kInvalidTarget, "non-finite initial position or yaw");
  }
  State s;
  s.in_stance = true;
  s.first_step = true;
  s.origin_ini_m = origin_ini_m;
  s.yaw_ini_rad = yaw_ini_rad;
  s.pose << origin_ini_m, 0.0, 0.0, 0.0, yaw_ini_rad;
  s.forces_N = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(solver_.contact_count()));
  s.jacobian_valid = false;
  state_ = std::move(s);
}

void PoseEstimator::end_stance() {
  state_.in_stance = false;
}

void PoseEstimator::check_target(const StanceTarget& t, const State& s) const {
  if (!s.in_stance) {
    fail(PoseErrorKind::kInvalidTarget, "not in stance: call begin_stance()");
  }
  if (!t.force_N.allFinite() || !t.zmp_m.allFinite()) {
    fail(PoseErrorKind::kInvalidTarget, "non-finite desired force or ZMP");
  }
  if (!(t.force_N.z() > 0)) {
    fail(PoseErrorKind::kInvalidTarget,
         "desired normal force " + str(t.force_N.z()) + " N <= 0: the foot is not in contact");
  }
  const double cone = (1 - options_.friction_margin) * mu_ * t.force_N.z();
  if (t.force_N.head<2>().norm() > cone) {
    fail(PoseErrorKind::kForceBeyondCapacity,
         "desired tangential force " + str(t.force_N.head<2>().norm()) + " N exceeds " + str(cone) +
             " N (friction cone with margin): the sole would slide");
  }
  if (t.force_N.z() > capacity_N_) {
    fail(PoseErrorKind::kForceBeyondCapacity,
         "desired normal force " + str(t.force_N.z()) + " N exceeds the sole's " +
             str(capacity_N_) + " N (compression beyond " + str(options_.max_compression_ratio) +
             " of the thickness)");
  }
  const FootPose estimate = to_pose(s.pose);
  const Eigen::Vector3d zmp(t.zmp_m.x(), t.zmp_m.y(), 0.0);
  const Eigen::Vector3d local = estimate.rotation().transpose() * (zmp - estimate.origin_m);
  const Eigen::Vector2d local_xy = local.head<2>();
  const double margin = stability_margin(*footprint_, local_xy).margin_m;
  if (!(margin >= options_.zmp_margin_m)) {
    fail(PoseErrorKind::kZmpOutsideSole,
         "desired ZMP (" + str(t.zmp_m.x()) + ", " + str(t.zmp_m.y()) + ") m is " +
             (margin < 0 ? str(-margin) + " m outside" : str(margin) + " m inside") +
             " the sole's footprint (need >= " + str(options_.zmp_margin_m) + " m inside)");
  }
}

ContactProblem PoseEstimator::problem(const State& s, const Vector6d& x) const {
  ContactProblem p;
  const FootPose pose = to_pose(x);
  p.pose = {pose.origin_m, pose.rotation()};
  p.friction_coefficient = mu_;
  if (s.first_step) {  // eq. 21: under the nodes at first contact, current roll and pitch
    const Eigen::Matrix3d r = rotation_from_rpy(RollPitchYaw<double>{x(3), x(4), s.yaw_ini_rad});
    for (const auto& free : solver_.free_positions()) {
      p.reference_m.emplace_back(s.origin_ini_m + (r * free).head<2>());
    }
  } else {
    p.reference_m = s.references_m;
  }
  return p;
}

PoseEstimator::Vector6d PoseEstimator::residual_of(const ContactSolution& c,
                                                   const StanceTarget& t) {
  const auto& f = c.force_N;
  const auto& p = c.position_m;
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  double torque = 0;
  for (Eigen::Index i = 0; i < f.size(); i += 3) {
    total += f.segment<3>(i);
    moment += p.segment<2>(i) * f(i + 2);
    torque += (p(i) - t.zmp_m.x()) * f(i + 1) - (p(i + 1) - t.zmp_m.y()) * f(i);
  }
  Vector6d r;
  r.head<3>() = total - t.force_N;
  // Without any normal force the ZMP is undefined: leave the force error to act alone.
  r.segment<2>(3) =
      total.z() > 0 ? (moment / total.z() - t.zmp_m).eval() : Eigen::Vector2d::Zero().eval();
  r(5) = torque;
  return r;
}

PoseEstimator::Evaluation PoseEstimator::evaluate(const State& s, const StanceTarget& t,
                                                  const Vector6d& x, const Eigen::VectorXd& warm,
                                                  double tolerance, Counters& counters) const {
  Evaluation e{Vector6d::Zero(), solver_.solve(problem(s, x), warm, tolerance), tolerance};
  ++counters.solves;
  counters.sweeps += e.contact.sweeps;
  e.residual = residual_of(e.contact, t);
  return e;
}

double PoseEstimator::scaled_error(const Vector6d& r, const StanceTarget& t) const {
  return std::max({r.head<3>().norm() / (options_.force_tolerance_rel * t.force_N.norm()),
                   r.segment<2>(3).norm() / options_.zmp_tolerance_m,
                   std::abs(r(5)) / options_.torque_tolerance_Nm});
}

PoseEstimator::Matrix6d PoseEstimator::finite_difference_jacobian(const State& s,
                                                                  const StanceTarget& t,
                                                                  const Vector6d& x,
                                                                  const Eigen::VectorXd& warm,
                                                                  Counters& counters) const {
  const double tol = options_.jacobian_contact_tolerance;
  const Evaluation base = evaluate(s, t, x, warm, tol, counters);
  ++counters.jacobians;
  Matrix6d j;
  for (int c = 0; c < 6; ++c) {
    const double h = c < 3 ? options_.fd_step_m : options_.fd_step_rad;
    Vector6d xh = x;
    xh(c) += h;
    j.col(c) =
        (evaluate(s, t, xh, base.contact.force_N, tol, counters).residual - base.residual) / h;
  }
  return j;
}

PoseSolution PoseEstimator::finish(const StanceTarget& t, const Vector6d& x,
                                   const Evaluation& e) const {
  PoseSolution out;
  out.pose = to_pose(x);
  const Eigen::Matrix3d r = out.pose.rotation();
  out.ankle_position_m = out.pose.origin_m + r * ankle_in_sole_m_;
  out.contact = e.contact;
  for (std::size_t a = 0; a < solver_.contact_count(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    out.total_force_N += e.contact.force_N.segment<3>(i);
    const Eigen::Vector3d u =
        r.transpose() * (e.contact.position_m.segment<3>(i) - out.pose.origin_m) -
        solver_.free_positions()[a];
    out.max_compression_m = std::max(out.max_compression_m, u.z());
    out.max_displacement_m = std::max(out.max_displacement_m, u.norm());
    if (e.contact.state[a] != ContactState::kOpen) {
      out.contact_area_m2 += node_area_m2_[a];
    }
  }
  out.zmp_m = e.residual.segment<2>(3) + t.zmp_m;
  out.vertical_torque_Nm = e.residual(5);
  return out;
}

void PoseEstimator::check_compression(const PoseSolution& p) const {
  if (p.max_compression_m > options_.max_compression_ratio * thickness_m_) {
    fail(PoseErrorKind::kForceBeyondCapacity,
         "the sole would be compressed by " + str(p.max_compression_m * 1e3) + " mm, more than " +
             str(options_.max_compression_ratio) + " of its " + str(thickness_m_ * 1e3) +
             " mm thickness (outside the small-strain model)");
  }
}

void PoseEstimator::fail_not_converged(const StanceTarget& t, const Vector6d& x,
                                       const Evaluation& e, const std::string& why) const {
  check_compression(finish(t, x, e));  // a sole squeezed flat is a capacity problem
  fail(PoseErrorKind::kNotConverged, why);
}

double PoseEstimator::contact_tolerance(double error) const {
  const double final_tol = solver_.options().relative_tolerance;
  return std::clamp(final_tol * 0.01 * error, final_tol, options_.loose_contact_tolerance);
}

// One damped quasi-Newton step from (x, cur); updates the Jacobian (Broyden) when it succeeds.
bool PoseEstimator::newton_step(State& s, const StanceTarget& t, Vector6d& x, Evaluation& cur,
                                double error, Counters& counters) const {
  const Eigen::FullPivLU<Matrix6d> lu(s.jacobian);
  if (lu.rank() < 6) {
    return false;
  }
  const Vector6d dx = -lu.solve(cur.residual);
  double alpha = 1;
  for (int halving = 0; halving < 12; ++halving, alpha *= 0.5) {
    const Vector6d xt = x + alpha * dx;
    Evaluation trial;
    try {
      // Newton usually gains orders of magnitude: solve the trial for the error expected.
      trial = evaluate(s, t, xt, cur.contact.force_N, contact_tolerance(1e-2 * error), counters);
    } catch (const ContactError&) {
      continue;
    }
    if (scaled_error(trial.residual, t) < (1 - 1e-4 * alpha) * error) {
      const Vector6d step = xt - x;
      s.jacobian += (trial.residual - cur.residual - s.jacobian * step) * step.transpose() /
                    step.squaredNorm();
      x = xt;
      cur = std::move(trial);
      return true;
    }
  }
  return false;
}

PoseEstimator::NewtonResult PoseEstimator::newton(State& s, const StanceTarget& t) const {
  const double final_tol = solver_.options().relative_tolerance;
  NewtonResult n{s.pose, {}, {}};
  Counters& c = n.counters;
  // Within a stance the last contact solution still solves the contact problem at the last pose
  // (its deformed positions are the new references): the residual for the new target needs no
  // solve.
  n.e = s.last ? Evaluation{residual_of(s.last->contact, t), s.last->contact, final_tol}
               : evaluate(s, t, n.x, s.forces_N, options_.loose_contact_tolerance, c);
  bool fresh_jacobian = false;
  if (!s.jacobian_valid) {
    s.jacobian = finite_difference_jacobian(s, t, n.x, n.e.contact.force_N, c);
    s.jacobian_valid = fresh_jacobian = true;
  }
  while (true) {
    const double error = scaled_error(n.e.residual, t);
    if (error <= 1 && n.e.tolerance <= final_tol) {
      return n;
    }
    if (n.e.tolerance > contact_tolerance(error)) {  // sharpen the contact before judging
      n.e = evaluate(s, t, n.x, n.e.contact.force_N, contact_tolerance(error), c);
      continue;
    }
    if (c.iterations++ >= options_.max_iterations) {
      fail_not_converged(t, n.x, n.e,
                         "no convergence in " + std::to_string(options_.max_iterations) +
                             " Newton steps (scaled residual " + str(error) + ")");
    }
    if (newton_step(s, t, n.x, n.e, error, c)) {
      fresh_jacobian = false;
      continue;
    }
    if (fresh_jacobian) {
      fail_not_converged(t, n.x, n.e,
                         "the Newton step does not reduce the residual even with a fresh "
                         "Jacobian (scaled residual " +
                             str(error) + ")");
    }
    s.jacobian = finite_difference_jacobian(s, t, n.x, n.e.contact.force_N, c);
    fresh_jacobian = true;
  }
}

const PoseSolution& PoseEstimator::step(const StanceTarget& target) {
  State s = state_;
  check_target(target, s);
  if (s.first_step) {  // flat rigid-sole guess: sinks by F^d_n over the bonded stiffness
    s.pose(2) = -target.force_N.z() / bonded_stiffness_N_per_m_;
  }
  const NewtonResult n = newton(s, target);
  PoseSolution out = finish(target, n.x, n.e);
  check_compression(out);
  out.iterations = n.counters.iterations;
  out.contact_solves = n.counters.solves;
  out.jacobian_evaluations = n.counters.jacobians;
  out.contact_sweeps = n.counters.sweeps;
  s.pose = n.x;
  s.forces_N = n.e.contact.force_N;
  s.references_m.clear();
  for (Eigen::Index i = 0; i < n.e.contact.position_m.size(); i += 3) {
    s.references_m.emplace_back(n.e.contact.position_m.segment<2>(i));
  }
  s.first_step = false;
  s.last = std::move(out);
  state_ = std::move(s);
  return *state_.last;
}

std::vector<Eigen::Vector3d> PoseEstimator::deformed_mesh() const {
  if (!state_.last) {
    return {};
  }
  const PoseSolution& p = *state_.last;
  const Eigen::Matrix3d r = p.pose.rotation();
  Eigen::VectorXd f_sole(p.contact.force_N.size());
  for (Eigen::Index i = 0; i < f_sole.size(); i += 3) {
    f_sole.segment<3>(i) = r.transpose() * p.contact.force_N.segment<3>(i);
  }
  const auto u = sole_.displacements(f_sole);
  std::vector<Eigen::Vector3d> out;
  out.reserve(u.size());
  for (std::size_t n = 0; n < u.size(); ++n) {
    out.emplace_back(p.pose.origin_m + r * (sole_.mesh().nodes_m[n] + u[n]));
  }
  return out;
}

Eigen::Vector3d PoseEstimator::rigid_ankle_position_m() const {
  const Eigen::Vector3d origin(state_.origin_ini_m.x(), state_.origin_ini_m.y(), 0.0);
  return origin +
         rotation_from_rpy(RollPitchYaw<double>{0.0, 0.0, state_.yaw_ini_rad}) * ankle_in_sole_m_;
}

}  // namespace plantar::sole
