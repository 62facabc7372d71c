#include "plantar/sim/softfoot_simulator.hpp"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace plantar::sim {
namespace {

using softfoot::kBodyCount;
using softfoot::kPadCount;
using softfoot::kPairCount;
using softfoot::kPinCount;
using softfoot::Poses;
using softfoot::Vec2;

// Unknowns: 12 poses (x, y, β), then the multipliers of the pins (2 each), the pairs (2 each),
// the guide (ankle x) and, for the zero-load posture only, the hold (ankle height, p's angle).
constexpr int kPoseUnknowns = 3 * kBodyCount;
constexpr int kPinRows = kPoseUnknowns;
constexpr int kPairRows = kPinRows + 2 * kPinCount;
constexpr int kGuideRow = kPairRows + 2 * kPairCount;
constexpr int kHoldRows = kGuideRow + 1;
constexpr int kUnknownsLoaded = kHoldRows;
constexpr int kUnknownsHeld = kHoldRows + 2;

// Constraint rows (metres) are weighed as forces through this stiffness: 1 µm ~ 1 mN.
constexpr double kConstraintScale_N_per_m = 1e3;

struct Problem {
  const SoftFootParams* params = nullptr;
  const Terrain* terrain = nullptr;
  double load_N = 0;
  bool hold_height = false;  // zero-load: the foot is also held at its design height and pitch
  double hold_y_m = 0;
  double fixed_tension_N = -1;  // >= 0: a constant tendon tension instead of the elastic law
  // Pad friction (issue 26): where each stuck pad's contact point is anchored (NaN: free).
  const std::array<double, kPadCount>* anchors_x_m = nullptr;
  // Joint friction (issue 26): the relative angle each pin, then each pair, is stuck at (NaN: none).
  const std::array<double, kPinCount + kPairCount>* joint_anchors_rad = nullptr;
  int size() const { return hold_height ? kUnknownsHeld : kUnknownsLoaded; }
};

// Index of unknown k (0 x, 1 y, 2 β) of a body's pose.
constexpr std::size_t pose_unknown(int body, int k) {
  return 3 * static_cast<std::size_t>(body) + k;
}

Poses poses_of(const double* z) {
  Poses poses{};
  for (int b = 0; b < kBodyCount; ++b) {
    poses[b] = {z[pose_unknown(b, 0)], z[pose_unknown(b, 1)], z[pose_unknown(b, 2)]};
  }
  return poses;
}

// Pad force law (SoftFootContactParams): C¹ from zero to linear.
double pad_force_N(const SoftFootContactParams& c, double penetration_m) {
  if (penetration_m <= 0) {
    return 0.0;
  }
  if (penetration_m < c.onset_m) {
    return c.stiffness_N_per_m * penetration_m * penetration_m / (2.0 * c.onset_m);
  }
  return c.stiffness_N_per_m * (penetration_m - 0.5 * c.onset_m);
}

double pad_energy_J(const SoftFootContactParams& c, double d) {
  if (d <= 0) {
    return 0.0;
  }
  const double k = c.stiffness_N_per_m, d0 = c.onset_m;
  if (d < d0) {
    return k * d * d * d / (6.0 * d0);
  }
  return k * (0.5 * d * d - 0.5 * d0 * d + d0 * d0 / 6.0);
}

// Pad friction (issue 26, H-1 broken): a stuck pad's contact point is held to its anchor by a
// tangential spring that saturates smoothly at the Coulomb limit, f_t = -mu f_n tanh(k_t d /
// (mu f_n)), d = x - anchor; the anchor follows a sliding pad (update_anchors) so the force
// remembers the loading path, as stick-slip friction does.
double friction_force_N(const SoftFootParams& p, const PadState& s, double anchor_x_m) {
  const double limit = p.pad_friction_coefficient * s.force_N;
  if (!std::isfinite(anchor_x_m) || !(limit > 1e-9)) {
    return 0.0;
  }
  return -limit * std::tanh(p.pad_tangential_stiffness_N_per_m * (s.centre_m.x() - anchor_x_m) /
                            limit);
}

// Joint friction (issue 26, hysteresis in the pins and Rolamite pairs): the same saturating stick
// law on a joint's relative angle, t = -tau_f tanh(k (theta - anchor) / tau_f).
double joint_friction_Nm(const SoftFootParams& p, double theta_rad, double anchor_rad) {
  const double limit = p.joint_friction_torque_Nm;
  if (!std::isfinite(anchor_rad) || !(limit > 0)) {
    return 0.0;
  }
  return -limit * std::tanh(p.joint_friction_stiffness_Nm_per_rad * (theta_rad - anchor_rad) / limit);
}

// The relative angle of joint j: pins 0..kPinCount-1, then the pairs.
double joint_angle_rad(const softfoot::SoftFootModel& m, const Poses& poses, int j) {
  return j < kPinCount ? softfoot::relative_angle_rad(poses, m.pins[j].body_a, m.pins[j].body_b)
                       : softfoot::relative_angle_rad(poses, m.pairs[j - kPinCount].body_a,
                                                      m.pairs[j - kPinCount].body_b);
}

// The highest post top under x (-1 if none).
int post_under(const Terrain& terrain, double x_m) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(terrain.size()); ++i) {
    const Post& post = terrain[i];
    if (std::abs(x_m - post.x_m) <= post.half_width_m &&
        (best < 0 || post.top_m > terrain[best].top_m)) {
      best = i;
    }
  }
  return best;
}

PadState pad_state(const SoftFootParams& p, const Terrain& terrain, const Poses& poses, int k) {
  const softfoot::Pad& pad = p.model.pads[k];
  PadState s;
  s.centre_m = softfoot::world_point(poses[pad.body],
                                     pad.centre_m + Vec2{p.contact_offset_x_m[k], 0.0});
  s.post = post_under(terrain, s.centre_m.x());
  if (s.post >= 0) {
    s.penetration_m = terrain[s.post].top_m - (s.centre_m.y() - pad.radius_m);
    s.force_N = pad_force_N(p.contact, s.penetration_m);
    s.touching = s.penetration_m > 0;
  }
  return s;
}

// Accumulates a force applied at a world point into the gradient dU/dq (a force lowers U along
// its direction, hence the minus).
void add_force(double* grad, const Poses& poses, int body, const Vec2& at, const Vec2& force) {
  const Vec2 lever = at - Vec2{poses[body].x_m, poses[body].y_m};
  grad[pose_unknown(body, 0)] -= force.x();
  grad[pose_unknown(body, 1)] -= force.y();
  grad[pose_unknown(body, 2)] -= softfoot::cross(lever, force);
}

void add_spring(double* grad, int body_a, int body_b, double torque_Nm) {
  grad[pose_unknown(body_b, 2)] += torque_Nm;
  grad[pose_unknown(body_a, 2)] -= torque_Nm;
}

// dU/dq of the springs, the tendon, the pads and the load.
void energy_gradient(const Problem& pb, const Poses& poses, double* grad) {
  const softfoot::SoftFootModel& m = pb.params->model;
  for (const auto& pin : m.pins) {
    add_spring(grad, pin.body_a, pin.body_b,
               softfoot::pin_spring_torque_Nm(
                   pin, softfoot::relative_angle_rad(poses, pin.body_a, pin.body_b)));
  }
  for (const auto& pair : m.pairs) {
    add_spring(grad, pair.body_a, pair.body_b,
               softfoot::pair_spring_torque_Nm(
                   pair, softfoot::relative_angle_rad(poses, pair.body_a, pair.body_b)));
  }
  if (pb.joint_anchors_rad != nullptr) {
    for (int j = 0; j < kPinCount + kPairCount; ++j) {
      const int a = j < kPinCount ? m.pins[j].body_a : m.pairs[j - kPinCount].body_a;
      const int b = j < kPinCount ? m.pins[j].body_b : m.pairs[j - kPinCount].body_b;
      // A spring torque enters as +dU/dtheta: friction opposes, so it enters with its sign flipped.
      add_spring(grad, a, b,
                 -joint_friction_Nm(*pb.params, joint_angle_rad(m, poses, j),
                                    (*pb.joint_anchors_rad)[j]));
    }
  }
  // The leg's ankle spring acts between the guided leg (fixed orientation) and p.
  grad[pose_unknown(m.load_body, 2)] +=
      softfoot::leg_ankle_torque_Nm(m, poses[m.load_body].angle_rad);
  const softfoot::TendonGeometry tendon = softfoot::tendon_geometry(m, poses);
  const double tension =
      pb.fixed_tension_N >= 0 ? pb.fixed_tension_N : softfoot::tendon_tension_N(m, tendon.length_m);
  for (int k = 0; k < softfoot::kRoutePointCount; ++k) {
    add_force(grad, poses, m.tendon_route[k].body, tendon.points_m[k],
              tension * tendon.unit_force[k]);
  }
  add_force(grad, poses, m.load_body, softfoot::world_point(poses[m.load_body], m.load_point_m),
            Vec2{0.0, -pb.load_N});
  for (int k = 0; k < kPadCount; ++k) {
    const PadState s = pad_state(*pb.params, *pb.terrain, poses, k);
    if (s.force_N > 0) {
      const double anchor = pb.anchors_x_m != nullptr ? (*pb.anchors_x_m)[k] : NAN;
      add_force(grad, poses, m.pads[k].body, s.centre_m,
                Vec2{friction_force_N(*pb.params, s, anchor), s.force_N});
    }
  }
}

// Adds Gᵀλ to grad and writes the constraint values g(q) into rows.
void constraint_terms(const Problem& pb, const Poses& poses, const double* z, double* grad,
                      double* rows) {
  const softfoot::SoftFootModel& m = pb.params->model;
  for (int i = 0; i < kPinCount; ++i) {
    const auto& pin = m.pins[i];
    const Vec2 lambda{z[kPinRows + 2 * i], z[kPinRows + 2 * i + 1]};
    const Vec2 at_a = softfoot::world_point(poses[pin.body_a], pin.point_m);
    const Vec2 at_b = softfoot::world_point(poses[pin.body_b], pin.point_m);
    add_force(grad, poses, pin.body_b, at_b, -lambda);
    add_force(grad, poses, pin.body_a, at_a, lambda);
    rows[kPinRows + 2 * i] = at_b.x() - at_a.x();
    rows[kPinRows + 2 * i + 1] = at_b.y() - at_a.y();
  }
  for (int i = 0; i < kPairCount; ++i) {
    const auto& pair = m.pairs[i];
    const Vec2 lambda{z[kPairRows + 2 * i], z[kPairRows + 2 * i + 1]};
    const Vec2 e = softfoot::direction(softfoot::pair_link_angle_rad(
        pair, poses[pair.body_a].angle_rad, poses[pair.body_b].angle_rad));
    // g = C_b - C_a - 2R e(φ): Gᵀλ is -λ at C_b - R e on b and +λ at C_a + R e on a (both the
    // rolling contact point once g = 0).
    const Vec2 ca = softfoot::world_point(poses[pair.body_a], pair.centre_a_m);
    const Vec2 cb = softfoot::world_point(poses[pair.body_b], pair.centre_b_m);
    add_force(grad, poses, pair.body_b, cb - pair.radius_m * e, -lambda);
    add_force(grad, poses, pair.body_a, ca + pair.radius_m * e, lambda);
    const Vec2 g = cb - ca - 2.0 * pair.radius_m * e;
    rows[kPairRows + 2 * i] = g.x();
    rows[kPairRows + 2 * i + 1] = g.y();
  }
  const Vec2 ankle = softfoot::world_point(poses[m.load_body], m.load_point_m);
  add_force(grad, poses, m.load_body, ankle, Vec2{-z[kGuideRow], 0.0});
  rows[kGuideRow] = ankle.x() - m.load_point_m.x();
  if (pb.hold_height) {
    add_force(grad, poses, m.load_body, ankle, Vec2{0.0, -z[kHoldRows]});
    grad[pose_unknown(m.load_body, 2)] += z[kHoldRows + 1];
    rows[kHoldRows] = ankle.y() - pb.hold_y_m;
    rows[kHoldRows + 1] = poses[m.load_body].angle_rad;
  }
}

// Row weights that make every residual a force: N, N·m / length scale, m · k_scale.
double row_scale(const SoftFootParams& p, int row) {
  if (row < kPoseUnknowns) {
    return row % 3 == 2 ? 1.0 / p.solver.length_scale_m : 1.0;
  }
  return kConstraintScale_N_per_m;
}

void kkt_residual(const Problem& pb, const double* z, double* out) {
  const Poses poses = poses_of(z);
  std::fill(out, out + pb.size(), 0.0);
  energy_gradient(pb, poses, out);
  constraint_terms(pb, poses, z, out, out);
}

double max_scaled_residual(const Problem& pb, const std::vector<double>& z) {
  std::vector<double> r(pb.size());
  kkt_residual(pb, z.data(), r.data());
  double worst = 0;
  for (int i = 0; i < pb.size(); ++i) {
    worst = std::max(worst, std::abs(r[i]) * row_scale(*pb.params, i));
  }
  return worst;
}

int kinsol_residual(N_Vector u, N_Vector f, void* user_data) {
  const auto* pb = static_cast<const Problem*>(user_data);
  kkt_residual(*pb, N_VGetArrayPointer(u), N_VGetArrayPointer(f));
  for (int i = 0; i < pb->size(); ++i) {
    if (!std::isfinite(N_VGetArrayPointer(f)[i])) {
      return 1;  // recoverable: KINSOL's line search backs off
    }
  }
  return 0;
}

// SUNDIALS objects of one KINSOL solve, released in any case.
class KinsolRun {
 public:
  explicit KinsolRun(int n) : n_(n) {
    check(SUNContext_Create(nullptr, &ctx_) == 0, "SUNContext_Create");
    u_ = N_VNew_Serial(n, ctx_);
    u_scale_ = N_VNew_Serial(n, ctx_);
    f_scale_ = N_VNew_Serial(n, ctx_);
    matrix_ = SUNDenseMatrix(n, n, ctx_);
    solver_ = SUNLinSol_Dense(u_, matrix_, ctx_);
    mem_ = KINCreate(ctx_);
    check(u_ != nullptr && u_scale_ != nullptr && f_scale_ != nullptr && matrix_ != nullptr &&
              solver_ != nullptr && mem_ != nullptr,
          "allocation");
    // Once per KINSOL memory: a second KINInit + KINSetLinearSolver (one per solve() before)
    // leaked the previous linear solver interface (LeakSanitizer, docs/sanitizers.md).
    check(KINInit(mem_, kinsol_residual, u_) == KIN_SUCCESS, "KINInit");
    check(KINSetLinearSolver(mem_, solver_, matrix_) == KIN_SUCCESS, "KINSetLinearSolver");
  }
  ~KinsolRun() {
    KINFree(&mem_);
    SUNLinSolFree(solver_);
    SUNMatDestroy(matrix_);
    N_VDestroy(f_scale_);
    N_VDestroy(u_scale_);
    N_VDestroy(u_);
    SUNContext_Free(&ctx_);
  }
  KinsolRun(const KinsolRun&) = delete;
  KinsolRun& operator=(const KinsolRun&) = delete;

  // Newton from z (updated in place); returns false if KINSOL gave up.
  bool solve(Problem& pb, std::vector<double>& z, int& iterations) {
    const SoftFootParams& p = *pb.params;
    double* u = N_VGetArrayPointer(u_);
    double* us = N_VGetArrayPointer(u_scale_);
    double* fs = N_VGetArrayPointer(f_scale_);
    for (int i = 0; i < n_; ++i) {
      u[i] = z[i];
      fs[i] = row_scale(p, i);
      us[i] = i < kPoseUnknowns ? (i % 3 == 2 ? 10.0 : 100.0) : 0.1;
    }
    check(KINSetUserData(mem_, &pb) == KIN_SUCCESS, "KINSetUserData");
    KINSetFuncNormTol(mem_, p.solver.force_tolerance_N);
    KINSetScaledStepTol(mem_, 1e-16);
    KINSetNumMaxIters(mem_, p.solver.max_newton_iterations);
    KINSetMaxSetupCalls(mem_, 1);  // a fresh Jacobian every iteration: full Newton
    KINSetPrintLevel(mem_, 0);
    KINSetErrHandlerFn(mem_, silent, nullptr);  // failures are reported by the return value
    const int flag = KINSol(mem_, u_, KIN_LINESEARCH, u_scale_, f_scale_);
    long int nni = 0;
    KINGetNumNonlinSolvIters(mem_, &nni);
    iterations += static_cast<int>(nni);
    std::vector<double> candidate(u, u + n_);
    // The residual decides: KINSOL tests an initial guess against 0.01 * tolerance and may then
    // report a line-search failure for a guess that was already converged to rounding.
    const bool stopped_iterating = flag >= 0 || flag == KIN_LINESEARCH_NONCONV ||
                                   flag == KIN_MAXITER_REACHED || flag == KIN_MXNEWT_5X_EXCEEDED ||
                                   flag == KIN_LINESEARCH_BCFAIL;
    const bool converged = stopped_iterating &&
                           max_scaled_residual(pb, candidate) <= 100.0 * p.solver.force_tolerance_N;
    if (converged) {
      z = std::move(candidate);
    }
    return converged;
  }

 private:
  static void silent(int, const char*, const char*, char*, void*) {}
  static void check(bool ok, const char* what) {
    if (!ok) {
      throw std::runtime_error(std::string("KINSOL set-up failed: ") + what);
    }
  }

  int n_;
  SUNContext ctx_ = nullptr;
  N_Vector u_ = nullptr, u_scale_ = nullptr, f_scale_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver solver_ = nullptr;
  void* mem_ = nullptr;
};

SoftFootEquilibrium equilibrium_from(const Problem& pb, const std::vector<double>& z,
                                     int iterations) {
  const SoftFootParams& p = *pb.params;
  SoftFootEquilibrium eq;
  eq.poses = poses_of(z.data());
  for (int k = 0; k < kPadCount; ++k) {
    eq.pads[k] = pad_state(p, *pb.terrain, eq.poses, k);
    if (pb.anchors_x_m != nullptr && eq.pads[k].force_N > 0) {
      eq.pads[k].tangential_force_N = friction_force_N(p, eq.pads[k], (*pb.anchors_x_m)[k]);
    }
  }
  for (int i = 0; i < kPinCount; ++i) {
    eq.pin_force_N[i] = -Vec2{z[kPinRows + 2 * i], z[kPinRows + 2 * i + 1]};
  }
  for (int i = 0; i < kPairCount; ++i) {
    eq.pair_force_N[i] = -Vec2{z[kPairRows + 2 * i], z[kPairRows + 2 * i + 1]};
  }
  eq.tendon_tension_N =
      softfoot::tendon_tension_N(p.model, softfoot::tendon_geometry(p.model, eq.poses).length_m);
  eq.load_N = pb.load_N;
  eq.guide_force_x_N = -z[kGuideRow];
  if (pb.hold_height) {
    eq.hold_force_y_N = -z[kHoldRows];
    eq.hold_moment_Nm = -z[kHoldRows + 1];
  }
  eq.newton_iterations = iterations;
  eq.max_residual = max_scaled_residual(pb, z);
  return eq;
}

// Upward shift that puts the lowest-reaching pad of the rigid posture at the terrain (negative:
// the foot must come down); +inf if no pad is above a post.
double rest_shift_m(const SoftFootParams& p, const Terrain& terrain, const Poses& poses) {
  double shift = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < kPadCount; ++k) {
    const PadState s = pad_state(p, terrain, poses, k);
    if (s.post >= 0) {
      shift = std::max(shift, s.penetration_m);
    }
  }
  return std::isfinite(shift) ? shift : std::numeric_limits<double>::infinity();
}

Poses tilted(const SoftFootParams& p, const Poses& poses, double tilt_rad, double shift_m) {
  const softfoot::SoftFootModel& m = p.model;
  const Vec2 ankle = softfoot::world_point(poses[m.load_body], m.load_point_m);
  Poses out = poses;
  for (softfoot::Pose2& pose : out) {
    const Vec2 o = ankle + softfoot::rotate(tilt_rad, Vec2{pose.x_m, pose.y_m} - ankle);
    pose = {o.x(), o.y() + shift_m, pose.angle_rad + tilt_rad};
  }
  return out;
}

// How the unloaded foot comes to rest on the terrain, free to pitch about the ankle: lowered
// until a pad touches, then rolled downhill (the ankle height falling) to the nearest local
// minimum, where a second pad touches on the other side of the ankle (the rest of a rigid foot
// under a load on the ankle); then pressed in by the contact law's onset so that the first
// Newton step sees a stiffness.
Poses rest_on_terrain(const SoftFootParams& p, const Terrain& terrain, const Poses& poses) {
  constexpr double kMaxTilt = 0.3;
  constexpr double kStep = 1e-3;
  // The ankle rises by this much at a tilt (it is the pivot): minimise it.
  const auto height = [&](double tilt) {
    return rest_shift_m(p, terrain, tilted(p, poses, tilt, 0));
  };
  if (!std::isfinite(height(0.0))) {
    throw std::runtime_error("SoftFootSimulator: no pad of the foot is above a post");
  }
  const double dir = height(kStep) < height(-kStep) ? 1.0 : -1.0;
  double at = 0.0;
  while (height(at + dir * kStep) < height(at)) {
    at += dir * kStep;
    if (std::abs(at) > kMaxTilt) {
      throw std::runtime_error("SoftFootSimulator: the terrain cannot carry the foot");
    }
  }
  double lo = at - kStep, hi = at + kStep;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 40; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (height(a) < height(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double tilt = 0.5 * (lo + hi);
  return tilted(p, poses, tilt, height(tilt) - p.contact.onset_m);
}

// Continuation: raises the parameter that set_value(pb, v) sets from 0 to target in `steps`
// steps, each solved by Newton from the previous solution; a failed step is halved.
// before_step(z) runs on the last solution before each step (friction's anchors follow it, so the
// solved equilibrium is the one for the anchors it used).
template <typename SetValue, typename BeforeStep = void (*)(const std::vector<double>&)>
void ramp(Problem& pb, std::vector<double>& z, double target, int steps, SetValue set_value,
          int& iterations, BeforeStep before_step = [](const std::vector<double>&) {}) {
  KinsolRun run(pb.size());
  double reached = 0;
  double step = target / steps;
  constexpr int kMaxHalvings = 10;
  int halvings = 0;
  while (reached < target) {
    const double next = std::min(target, reached + step);
    before_step(z);
    set_value(pb, next);
    std::vector<double> trial = z;
    if (run.solve(pb, trial, iterations)) {
      z = std::move(trial);
      reached = next;
    } else if (++halvings > kMaxHalvings) {
      throw std::runtime_error("SoftFootSimulator: no equilibrium found beyond " +
                               std::to_string(reached) + " of " + std::to_string(target));
    } else {
      step *= 0.5;
    }
  }
  if (target <= 0) {
    set_value(pb, 0.0);
    if (!run.solve(pb, z, iterations)) {
      throw std::runtime_error("SoftFootSimulator: no equilibrium found");
    }
  }
}

// The unloaded foot, held at its design height and pitch, with the pretension as a fixed force.
Problem unloaded_problem(const SoftFootParams& p, const Terrain& none) {
  return {&p, &none, 0.0, true, p.model.load_point_m.y(), p.zero_load_tendon_tension_N};
}

// The unloaded foot held at its design height, from the design posture with the tendon's
// pretension raised step by step.
std::vector<double> solve_unloaded(Problem& pb, double tension_N) {
  std::vector<double> z(pb.size(), 0.0);
  int iterations = 0;
  ramp(
      pb, z, tension_N, pb.params->solver.load_steps,
      [](Problem& p, double t) { p.fixed_tension_N = t; }, iterations);
  return z;
}

}  // namespace

// The rest length follows from the zero-load posture under the pretension, found with the
// tension held constant; the elastic tendon then holds that posture and tension.
SoftFootSimulator::SoftFootSimulator(const SoftFootParams& params) : params_(params) {
  if (!(params.pad_friction_coefficient >= 0 && params.pad_friction_coefficient <= 2)) {
    throw std::invalid_argument("SoftFootSimulator: SoftFootParams.pad_friction_coefficient = " +
                                std::to_string(params.pad_friction_coefficient) +
                                " must be in [0, 2]");
  }
  if (!(params.joint_friction_torque_Nm >= 0 && params.joint_friction_torque_Nm <= 1)) {
    throw std::invalid_argument("SoftFootSimulator: SoftFootParams.joint_friction_torque_Nm = " +
                                std::to_string(params.joint_friction_torque_Nm) +
                                " must be in [0, 1]");
  }
  if (!(params.joint_friction_stiffness_Nm_per_rad >= 1e-2 &&
        params.joint_friction_stiffness_Nm_per_rad <= 1e4)) {
    throw std::invalid_argument(
        "SoftFootSimulator: SoftFootParams.joint_friction_stiffness_Nm_per_rad = " +
        std::to_string(params.joint_friction_stiffness_Nm_per_rad) + " must be in [1e-2, 1e4]");
  }
  if (!(params.pad_tangential_stiffness_N_per_m >= 1e2 &&
        params.pad_tangential_stiffness_N_per_m <= 1e7)) {
    throw std::invalid_argument(
        "SoftFootSimulator: SoftFootParams.pad_tangential_stiffness_N_per_m = " +
        std::to_string(params.pad_tangential_stiffness_N_per_m) + " must be in [1e2, 1e7]");
  }
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    if (!(std::abs(params.contact_offset_x_m[k]) <= 0.01)) {
      throw std::invalid_argument("SoftFootSimulator: SoftFootParams.contact_offset_x_m[" +
                                  std::to_string(k) + "] = " +
                                  std::to_string(params.contact_offset_x_m[k]) +
                                  " must be within +-0.01 m");
    }
  }
  const Terrain none;
  Problem pb = unloaded_problem(params_, none);
  std::vector<double> z = solve_unloaded(pb, params_.zero_load_tendon_tension_N);
  const double length = softfoot::tendon_geometry(params_.model, poses_of(z.data())).length_m;
  params_.model.tendon_rest_length_m =
      length - softfoot::tendon_stretch_for_m(params_.model, params_.zero_load_tendon_tension_N);
  pb.fixed_tension_N = -1;
  int iterations = 0;
  KinsolRun run(pb.size());
  if (!run.solve(pb, z, iterations)) {
    throw std::runtime_error("SoftFootSimulator: the zero-load posture did not converge");
  }
  zero_load_ = equilibrium_from(pb, z, iterations);
}

SoftFootEquilibrium SoftFootSimulator::zero_load() const {
  return zero_load_;
}

SoftFootEquilibrium SoftFootSimulator::solve(const Terrain& terrain, double load_N) const {
  if (!std::isfinite(load_N) || !(load_N > 0)) {
    throw std::invalid_argument("SoftFootSimulator::solve: the load must be finite and > 0 N");
  }
  const SoftFootEquilibrium& free = zero_load_;
  // Homotopy in the terrain: every post starts at the lowest top (a level row of posts, on which
  // the foot settles flat under the full load), then the posts rise to their own heights.
  if (terrain.empty()) {
    throw std::runtime_error("SoftFootSimulator: no terrain");
  }
  double base_m = terrain.front().top_m;
  for (const Post& post : terrain) {
    base_m = std::min(base_m, post.top_m);
  }
  Terrain current = terrain;
  const auto raise_posts = [&](double s) {
    for (std::size_t i = 0; i < terrain.size(); ++i) {
      current[i].top_m = base_m + s * (terrain[i].top_m - base_m);
    }
  };
  raise_posts(0.0);
  Problem pb{&params_, &current, 0.0, false, 0.0};
  std::vector<double> z(pb.size(), 0.0);
  const Poses placed = rest_on_terrain(params_, current, free.poses);
  // The internal forces of the unloaded foot turn with it.
  const double tilt =
      placed[softfoot::kHeelArc].angle_rad - free.poses[softfoot::kHeelArc].angle_rad;
  for (int b = 0; b < kBodyCount; ++b) {
    z[pose_unknown(b, 0)] = placed[b].x_m;
    z[pose_unknown(b, 1)] = placed[b].y_m;
    z[pose_unknown(b, 2)] = placed[b].angle_rad;
  }
  for (int i = 0; i < kPinCount; ++i) {
    const Vec2 f = softfoot::rotate(tilt, free.pin_force_N[i]);
    z[kPinRows + 2 * i] = -f.x();
    z[kPinRows + 2 * i + 1] = -f.y();
  }
  for (int i = 0; i < kPairCount; ++i) {
    const Vec2 f = softfoot::rotate(tilt, free.pair_force_N[i]);
    z[kPairRows + 2 * i] = -f.x();
    z[kPairRows + 2 * i + 1] = -f.y();
  }
  int iterations = free.newton_iterations;
  // Pad friction: a pad sticks where it first touches; a pad pushed past the Coulomb limit slides,
  // its anchor following to the limit (return mapping before every continuation step).
  std::array<double, kPadCount> anchors;
  anchors.fill(NAN);
  if (params_.pad_friction_coefficient > 0) pb.anchors_x_m = &anchors;
  std::array<double, kPinCount + kPairCount> joint_anchors;
  joint_anchors.fill(NAN);
  if (params_.joint_friction_torque_Nm > 0) pb.joint_anchors_rad = &joint_anchors;
  const auto update_anchors = [&](const std::vector<double>& state) {
    const Poses poses = poses_of(state.data());
    if (pb.joint_anchors_rad != nullptr) {
      const double slip_rad =
          params_.joint_friction_torque_Nm / params_.joint_friction_stiffness_Nm_per_rad;
      for (int j = 0; j < kPinCount + kPairCount; ++j) {
        const double theta = joint_angle_rad(params_.model, poses, j);
        joint_anchors[j] = std::isfinite(joint_anchors[j])
                               ? std::clamp(joint_anchors[j], theta - slip_rad, theta + slip_rad)
                               : theta;
      }
    }
    if (pb.anchors_x_m == nullptr) return;
    for (int k = 0; k < kPadCount; ++k) {
      const PadState s = pad_state(params_, *pb.terrain, poses, k);
      if (s.force_N <= 0) {
        anchors[k] = NAN;  // lifted off: free again
      } else if (!std::isfinite(anchors[k])) {
        anchors[k] = s.centre_m.x();
      } else {
        const double slip_m =
            params_.pad_friction_coefficient * s.force_N / params_.pad_tangential_stiffness_N_per_m;
        anchors[k] = std::clamp(anchors[k], s.centre_m.x() - slip_m, s.centre_m.x() + slip_m);
      }
    }
  };
  ramp(
      pb, z, load_N, params_.solver.load_steps, [](Problem& p, double w) { p.load_N = w; },
      iterations, update_anchors);
  ramp(
      pb, z, 1.0, params_.solver.load_steps, [&](Problem&, double s) { raise_posts(s); },
      iterations, update_anchors);
  pb.terrain = &terrain;
  return equilibrium_from(pb, z, iterations);
}

softfoot::BodyAngles SoftFootEquilibrium::angles() const {
  softfoot::BodyAngles a{};
  for (int b = 0; b < kBodyCount; ++b) {
    a[b] = poses[b].angle_rad;
  }
  return a;
}

double SoftFootSimulator::potential_energy_J(const softfoot::Poses& poses, const Terrain& terrain,
                                             double load_N) const {
  const softfoot::SoftFootModel& m = params_.model;
  double u = 0;
  for (const auto& pin : m.pins) {
    const double th = softfoot::relative_angle_rad(poses, pin.body_a, pin.body_b);
    u += 0.5 * pin.stiffness_Nm_per_rad * th * th;
  }
  for (const auto& pair : m.pairs) {
    u += softfoot::pair_spring_energy_J(
        pair, softfoot::relative_angle_rad(poses, pair.body_a, pair.body_b));
  }
  u += softfoot::tendon_energy_J(m, softfoot::tendon_geometry(m, poses).length_m);
  const double tilt = poses[m.load_body].angle_rad;
  u += 0.5 * m.leg_ankle_stiffness_Nm_per_rad * tilt * tilt;
  for (int k = 0; k < kPadCount; ++k) {
    u += pad_energy_J(params_.contact, pad_state(params_, terrain, poses, k).penetration_m);
  }
  u += load_N * softfoot::world_point(poses[m.load_body], m.load_point_m).y();
  return u;
}

}  // namespace plantar::sim
