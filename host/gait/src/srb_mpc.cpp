#include "plantar/gait/srb_mpc.hpp"

#include <cmath>

#include "plantar/common/rotations.hpp"
#include "srb_mpc_layout.hpp"

namespace plantar::gait {
namespace {


using BlockB = SrbInputMatrix;

bool knots_finite(std::span<const MpcKnot> knots) {
  for (const MpcKnot& k : knots) {
    if (!std::isfinite(k.dt_s) || !(k.dt_s > 0) || !k.reference.allFinite() ||
        !k.com_for_lever_m.allFinite()) {
      return false;
    }
    for (const MpcFoot& f : k.feet) {
      if (!f.position_m.allFinite() || !f.ankle_axis_world.allFinite()) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

const char* to_string(MpcStatus status) {
  switch (status) {
    case MpcStatus::kOptimal:
      return "optimal";
    case MpcStatus::kNoStance:
      return "no stance foot";
    case MpcStatus::kInfeasible:
      return "infeasible (holding last feasible forces)";
    case MpcStatus::kIterationLimit:
      return "iteration limit (holding last feasible forces)";
    case MpcStatus::kBadInput:
      return "bad input (holding last feasible forces)";
  }
  return "?";
}

const char* to_string(MpcSolver solver) {
  return solver == MpcSolver::kRiccati ? "riccati" : "dense";
}

SrbState<double> srb_state(const Eigen::Vector3d& com_m, const Eigen::Matrix3d& rotation,
                           const Eigen::Vector3d& omega_world, const Eigen::Vector3d& velocity_mps,
                           double gravity_mps2) {
  const RollPitchYaw<double> e = rpy_from_rotation(rotation);
  SrbState<double> x;
  x << e.roll_rad, e.pitch_rad, e.yaw_rad, com_m, omega_world, velocity_mps, gravity_mps2;
  return x;
}

namespace {

// The new index of a warm-start constraint of a stance block: foot f at knot k keeps its
// meaning when the contact schedule over the horizon changes shape (a foot lands or lifts at
// some knot). -1 when its block no longer exists.
int renamed_block_constraint(const qp::ConstraintId& id,
                             const std::vector<std::array<int, 2>>& old_start,
                             const std::vector<std::array<int, 2>>& new_start, int width) {
  const std::size_t knots = std::min(old_start.size(), new_start.size());
  for (std::size_t k = 0; k < knots; ++k) {
    for (std::size_t s = 0; s < 2; ++s) {
      const int base = old_start[k][s];
      if (base >= 0 && id.index >= base && id.index < base + width) {
        return new_start[k][s] >= 0 ? new_start[k][s] + id.index - base : -1;
      }
    }
  }
  return -1;
}

std::vector<std::array<int, 2>> first_rows(const std::vector<std::array<int, 2>>& block) {
  std::vector<std::array<int, 2>> rows = block;
  for (auto& r : rows) {
    for (int& v : r) {
      v = v >= 0 ? v * kRowsPerFoot : -1;
    }
  }
  return rows;
}

// The previous solve's active set renamed into the new problem's numbering (bounds by their
// variable, contact rows by their block, tilt rows by their knot); constraints whose block
// is gone are left out. Keeps the warm start across schedule changes (issue 30).
void translate_warm_start(const std::vector<std::array<int, 2>>& old_foot,
                          const std::vector<std::array<int, 2>>& old_block, int old_tilt_base,
                          const std::vector<std::array<int, 2>>& new_foot,
                          const std::vector<std::array<int, 2>>& new_block, int new_tilt_base,
                          std::vector<qp::ConstraintId>& warm) {
  const auto old_rows = first_rows(old_block);
  const auto new_rows = first_rows(new_block);
  const auto knots = static_cast<int>(std::min(old_foot.size(), new_foot.size()));
  std::size_t kept = 0;
  for (const qp::ConstraintId& id : warm) {
    int index = -1;
    if (id.kind == qp::ConstraintKind::kBoundLower || id.kind == qp::ConstraintKind::kBoundUpper) {
      index = renamed_block_constraint(id, old_foot, new_foot, kSrbInputsPerFoot);
    } else if (old_tilt_base < 0 || id.index < old_tilt_base) {
      index = renamed_block_constraint(id, old_rows, new_rows, kRowsPerFoot);
    } else if (new_tilt_base >= 0 && (id.index - old_tilt_base) / 2 < knots) {
      index = new_tilt_base + id.index - old_tilt_base;  // 2 rows per knot
    }
    if (index >= 0) {
      warm[kept++] = {id.kind, index};
    }
  }
  warm.resize(kept);
}

}  // namespace

SrbMpc::SrbMpc(const MpcParams& params, const RobotParams& robot, MpcSolver solver)
    : params_(params), robot_(robot), solver_(solver) {
  if (!(params.horizon_s > 0) || params.knots < 1 || !(params.fz_min_N >= 0) ||
      !(params.fz_max_N > params.fz_min_N) || !(params.friction_coefficient > 0) ||
      !(params.force_weight_per_N2 > 0) || !(params.moment_weight_per_N2m2 > 0) ||
      !(params.state_weights.minCoeff() >= 0) || !params.state_weights.allFinite() ||
      !(params.tilt_limit_deg >= 0) || !(robot.mass_kg > 0) ||
      !(robot.inertia_diag_kgm2.minCoeff() > 0)) {
    throw GaitError("SrbMpc: bad parameters (horizon, knots, F_z bounds, weights, mass)");
  }
  body_.mass_kg = robot.mass_kg;
  body_.inertia_body_kgm2 = robot.inertia_diag_kgm2.asDiagonal();
  body_.gravity_mps2 = robot.gravity_mps2;
}

qp::Solver& SrbMpc::solver_for(int n, int m) {
  auto& slot = solvers_[{n, m}];
  if (!slot) {
    qp::Settings settings;
    settings.max_iterations = params_.max_iterations;
    slot = std::make_unique<qp::Solver>(qp::Dimensions{n, 0, m}, settings);
  }
  return *slot;
}

void SrbMpc::fallback(MpcStatus status, std::span<const MpcKnot> knots) {
  solution_.status = status;
  for (std::size_t s = 0; s < 2; ++s) {
    const bool stance = !knots.empty() && knots[0].feet[s].stance;
    solution_.wrench[s] =
        stance && last_feasible_stance_[s] ? last_feasible_[s] : AnkleWrench<double>{};
  }
}

const MpcSolution& SrbMpc::solve(const SrbState<double>& x0, std::span<const MpcKnot> knots) {
  solution_.inputs.clear();
  solution_.predicted.clear();
  solution_.warm_started = false;
  if (knots.empty() || !x0.allFinite() || !knots_finite(knots)) {
    fallback(MpcStatus::kBadInput, knots);
    return solution_;
  }
  const Layout lay(knots);
  const auto steps = static_cast<int>(knots.size());
  if (lay.count[0] == 0) {
    solution_.status = MpcStatus::kNoStance;
    solution_.wrench = {};
    return solution_;
  }
  const int n = lay.n;
  const bool tilt = params_.tilt_limit_deg > 0;
  const int m = kRowsPerFoot * lay.stance_blocks + (tilt ? 2 * steps : 0);

  // Model per knot.
  const double yaw = x0(srb::kTheta + 2);
  const SrbMatrix<double> a_c = srb_continuous_a(yaw);
  const Eigen::Matrix3d inv_iw = srb_inverse_world_inertia(body_, yaw);
  std::vector<SrbMatrix<double>> a(knots.size());
  std::vector<BlockB> b(knots.size());
  for (int k = 0; k < steps; ++k) {
    const MpcKnot& kn = knots[static_cast<std::size_t>(k)];
    a[static_cast<std::size_t>(k)] = srb_discrete_a(a_c, kn.dt_s);
    BlockB& bk = b[static_cast<std::size_t>(k)];
    bk.resize(kSrbStates, lay.count[static_cast<std::size_t>(k)]);
    int col = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      if (!kn.feet[s].stance) {
        continue;
      }
      const SrbFootInput<double> bc = srb_continuous_b(
          body_, inv_iw, Eigen::Vector3d(kn.feet[s].position_m - kn.com_for_lever_m),
          kn.feet[s].ankle_axis_world);
      bk.middleCols<kSrbInputsPerFoot>(col) = srb_discrete_b(a_c, bc, kn.dt_s);
      col += kSrbInputsPerFoot;
    }
  }
  SrbState<double> q_diag;
  q_diag << params_.state_weights, 0.0;
  solution_.inequalities = m;
  solution_.riccati = false;
  if (solver_ == MpcSolver::kRiccati && try_riccati(x0, knots, lay, a, b, q_diag, tilt)) {
    return solution_;
  }

  // Gradient: free response and the adjoint recursion.
  std::vector<SrbState<double>> err(knots.size());
  SrbState<double> xf = x0;
  for (int i = 0; i < steps; ++i) {
    xf = a[static_cast<std::size_t>(i)] * xf;
    err[static_cast<std::size_t>(i)] = xf - knots[static_cast<std::size_t>(i)].reference;
  }
  qp::Problem problem = qp::make_problem({n, 0, m});
  SrbState<double> lambda = SrbState<double>::Zero();
  for (int k = steps; k-- > 0;) {
    const auto ks = static_cast<std::size_t>(k);
    if (k + 1 < steps) {
      lambda = a[ks + 1].transpose() * lambda;
    }
    lambda += q_diag.cwiseProduct(err[ks]);
    problem.g.segment(lay.offset[ks], lay.count[ks]) = 2.0 * b[ks].transpose() * lambda;
  }

  // Hessian (2 x the cost's quadratic form) by the backward recursion, plus tilt rows.
  qp::Matrix h = qp::Matrix::Zero(n, n);
  std::vector<BlockB> w(knots.size());
  int row = kRowsPerFoot * lay.stance_blocks;
  for (int k = 0; k < steps; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (lay.count[ks] == 0) {
      continue;
    }
    w[ks] = b[ks];
    for (int j = k + 1; j < steps; ++j) {
      w[static_cast<std::size_t>(j)] =
          a[static_cast<std::size_t>(j)] * w[static_cast<std::size_t>(j - 1)];
    }
    BlockB lam;
    for (int j = steps; j-- > k;) {
      const auto js = static_cast<std::size_t>(j);
      BlockB next = q_diag.asDiagonal() * w[js];
      if (j + 1 < steps) {
        next.noalias() += a[js + 1].transpose() * lam;
      }
      lam = next;
      if (lay.count[js] > 0) {
        h.block(lay.offset[js], lay.offset[ks], lay.count[js], lay.count[ks]) =
            2.0 * b[js].transpose() * lam;
      }
    }
    if (tilt) {
      for (int j = k; j < steps; ++j) {
        const auto js = static_cast<std::size_t>(j);
        problem.A.block(row + 2 * j, lay.offset[ks], 2, lay.count[ks]) = w[js].topRows<2>();
      }
    }
  }
  const qp::Matrix h_lower = h;
  h = h_lower.selfadjointView<Eigen::Lower>();
  for (int k = 0; k < steps; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    for (int v = 0; v < lay.count[ks]; v += kSrbInputsPerFoot) {
      const int o = lay.offset[ks] + v;
      for (int c = 0; c < 3; ++c) {
        h(o + c, o + c) += 2.0 * params_.force_weight_per_N2;
      }
      h(o + 3, o + 3) += 2.0 * params_.moment_weight_per_N2m2;
    }
  }

  // Contact constraints per stance foot and knot.
  const double mu = params_.friction_coefficient;
  problem.x_lower = qp::Vector::Constant(n, -qp::kInf);
  problem.x_upper = qp::Vector::Constant(n, qp::kInf);
  row = 0;
  for (int k = 0; k < steps; ++k) {
    for (std::size_t s = 0; s < 2; ++s) {
      const int o = lay.foot[static_cast<std::size_t>(k)][s];
      if (o < 0) {
        continue;
      }
      problem.x_lower(o + 2) = params_.fz_min_N;
      problem.x_upper(o + 2) = params_.fz_max_N;
      for (int axis = 0; axis < 2; ++axis) {  // |f_axis| <= mu f_z
        problem.A(row, o + axis) = 1.0;
        problem.A(row, o + 2) = -mu;
        problem.upper(row++) = 0.0;
        problem.A(row, o + axis) = 1.0;
        problem.A(row, o + 2) = mu;
        problem.lower(row++) = 0.0;
      }
      problem.A(row, o + 3) = 1.0;  // m_a >= -toe f_z
      problem.A(row, o + 2) = robot_.foot_toe_m;
      problem.lower(row++) = 0.0;
      problem.A(row, o + 3) = 1.0;  // m_a <= heel f_z
      problem.A(row, o + 2) = -robot_.foot_heel_m;
      problem.upper(row++) = 0.0;
    }
  }
  if (tilt) {
    const double lim = params_.tilt_limit_deg * kPi / 180.0;
    SrbState<double> x = x0;
    for (int i = 0; i < steps; ++i) {
      x = a[static_cast<std::size_t>(i)] * x;
      for (int r = 0; r < 2; ++r) {
        problem.lower(row + 2 * i + r) = -lim - x(r);
        problem.upper(row + 2 * i + r) = lim - x(r);
      }
    }
  }

  qp::Solver& solver = solver_for(n, m);
  qp::SolveReport report;
  try {
    solver.set_hessian(h);
    if (last_shape_ != std::make_pair(n, m) && !warm_.empty()) {
      translate_warm_start(last_foot_, last_block_, last_tilt_base_, lay.foot, lay.block,
                           tilt ? kRowsPerFoot * lay.stance_blocks : -1, warm_);
    }
    const bool warm = !warm_.empty();
    report = warm ? solver.solve(problem, warm_) : solver.solve(problem);
    solution_.warm_started = warm;
  } catch (const qp::InvalidInput&) {
    fallback(MpcStatus::kBadInput, knots);
    return solution_;
  }
  solution_.report = report;
  solution_.variables = n;
  solution_.inequalities = m;
  if (report.status != qp::Status::kOptimal) {
    last_shape_ = {-1, -1};
    warm_.clear();
    fallback(report.status == qp::Status::kInfeasible ? MpcStatus::kInfeasible
                                                      : MpcStatus::kIterationLimit,
             knots);
    return solution_;
  }
  publish(x0, knots, lay, a, b, solver.x(), solver.active_set(), tilt);
  return solution_;
}

// The optimum u (stacked stance inputs) and its active set become the solution and the next
// warm start.
void SrbMpc::publish(const SrbState<double>& x0, std::span<const MpcKnot> knots, const Layout& lay,
                     std::span<const SrbMatrix<double>> a, std::span<const SrbInputMatrix> b,
                     const qp::Vector& u, std::span<const qp::ConstraintId> active, bool tilt) {
  last_shape_ = {lay.n, solution_.inequalities};
  warm_.assign(active.begin(), active.end());
  last_foot_ = lay.foot;
  last_block_ = lay.block;
  last_tilt_base_ = tilt ? kRowsPerFoot * lay.stance_blocks : -1;
  SrbState<double> x = x0;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    Eigen::Matrix<double, 8, 1> all = Eigen::Matrix<double, 8, 1>::Zero();
    for (std::size_t s = 0; s < 2; ++s) {
      if (lay.foot[k][s] >= 0) {
        all.segment<4>(4 * static_cast<Eigen::Index>(s)) = u.segment<4>(lay.foot[k][s]);
      }
    }
    solution_.inputs.push_back(all);
    x = a[k] * x + b[k] * u.segment(lay.offset[k], lay.count[k]);
    solution_.predicted.push_back(x);
  }
  solution_.status = MpcStatus::kOptimal;
  for (std::size_t s = 0; s < 2; ++s) {
    AnkleWrench<double> wr;
    if (lay.foot[0][s] >= 0) {
      wr.force_N = u.segment<3>(lay.foot[0][s]);
      wr.ankle_moment_Nm = u(lay.foot[0][s] + 3);
    }
    solution_.wrench[s] = wr;
    last_feasible_[s] = wr;
    last_feasible_stance_[s] = lay.foot[0][s] >= 0;
  }
}

}  // namespace plantar::gait
