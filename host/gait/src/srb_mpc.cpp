#include "plantar/gait/srb_mpc.hpp"

#include <cmath>

#include "plantar/common/rotations.hpp"

namespace plantar::gait {
namespace {

constexpr int kRowsPerFoot = 6;  // friction pyramid (4), ZMP in the foot (2)
constexpr double kPi = 3.14159265358979323846;

using BlockB = Eigen::Matrix<double, kSrbStates, Eigen::Dynamic, Eigen::ColMajor, kSrbStates, 8>;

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

SrbState<double> srb_state(const Eigen::Vector3d& com_m, const Eigen::Matrix3d& rotation,
                           const Eigen::Vector3d& omega_world, const Eigen::Vector3d& velocity_mps,
                           double gravity_mps2) {
  const RollPitchYaw<double> e = rpy_from_rotation(rotation);
  SrbState<double> x;
  x << e.roll_rad, e.pitch_rad, e.yaw_rad, com_m, omega_world, velocity_mps, gravity_mps2;
  return x;
}

// Where each knot's stance inputs sit in the QP's variable vector.
struct SrbMpc::Layout {
  std::vector<int> offset;               // first variable of knot k
  std::vector<int> count;                // variables of knot k (4 per stance foot)
  std::vector<std::array<int, 2>> foot;  // variable of foot f's block at knot k, -1: swing
  int n = 0;
  int stance_blocks = 0;

  explicit Layout(std::span<const MpcKnot> knots) {
    for (const MpcKnot& k : knots) {
      offset.push_back(n);
      std::array<int, 2> f{-1, -1};
      for (int s = 0; s < 2; ++s) {
        if (k.feet[static_cast<std::size_t>(s)].stance) {
          f[static_cast<std::size_t>(s)] = n;
          n += kSrbInputsPerFoot;
          ++stance_blocks;
        }
      }
      foot.push_back(f);
      count.push_back(n - offset.back());
    }
  }
};

SrbMpc::SrbMpc(const MpcParams& params, const RobotParams& robot) : params_(params), robot_(robot) {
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
    const bool warm = last_shape_ == std::make_pair(n, m) && !warm_.empty();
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
  const qp::Vector& u = solver.x();
  last_shape_ = {n, m};
  warm_.assign(solver.active_set().begin(), solver.active_set().end());
  SrbState<double> x = x0;
  for (int k = 0; k < steps; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    Eigen::Matrix<double, 8, 1> all = Eigen::Matrix<double, 8, 1>::Zero();
    for (std::size_t s = 0; s < 2; ++s) {
      if (lay.foot[ks][s] >= 0) {
        all.segment<4>(4 * static_cast<Eigen::Index>(s)) = u.segment<4>(lay.foot[ks][s]);
      }
    }
    solution_.inputs.push_back(all);
    x = a[ks] * x + b[ks] * u.segment(lay.offset[ks], lay.count[ks]);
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
  return solution_;
}

}  // namespace plantar::gait
