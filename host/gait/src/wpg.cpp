#include "plantar/gait/wpg.hpp"

#include <algorithm>
#include <cmath>

#include "plantar/qp/solver.hpp"

namespace plantar::gait {
namespace {

constexpr int kCoeffs = 6;

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

// Value, first and second time derivative of u^j, u = (t - t0)/T, as rows over the 6 coefficients.
Eigen::Matrix<double, 3, kCoeffs> basis(double t, double t0, double len) {
  const double u = std::clamp((t - t0) / len, 0.0, 1.0);
  Eigen::Matrix<double, 3, kCoeffs> b = Eigen::Matrix<double, 3, kCoeffs>::Zero();
  for (int j = 0; j < kCoeffs; ++j) {
    b(0, j) = std::pow(u, j);
    if (j >= 1) {
      b(1, j) = j * std::pow(u, j - 1) / len;
    }
    if (j >= 2) {
      b(2, j) = j * (j - 1) * std::pow(u, j - 2) / (len * len);
    }
  }
  return b;
}

}  // namespace

WalkingPatternGenerator::WalkingPatternGenerator(const GaitPlan& plan, const WpgParams& params)
    : plan_(plan), params_(params) {
  if (!(params.lambda >= 0 && params.lambda <= 1) || !(params.epsilon >= 0) ||
      !(params.sample_period_s > 0) || !(params.foot_half_width_m > 0) ||
      !(params.sample_period_s < 0.5 * plan.gait().double_support_s)) {
    throw GaitError("WPG: lambda must be in [0, 1], epsilon >= 0, sample period < DSP / 2");
  }
  build_pieces();
  solve_axis(0);
  solve_axis(1);
  report_.variables_per_axis = variables_;
}

void WalkingPatternGenerator::build_pieces() {
  std::vector<double> times{0.0, plan_.walk_start_s(), plan_.walk_end_s(), plan_.duration_s()};
  for (const Footstep& f : plan_.footsteps()) {
    times.push_back(f.land_s);
    times.push_back(f.lift_s);
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(),
                          [](double a, double b) { return std::abs(a - b) < 1e-9; }),
              times.end());
  pieces_of_step_.assign(plan_.footsteps().size(), {});
  for (std::size_t i = 0; i < plan_.footsteps().size(); ++i) {
    const Footstep& f = plan_.footsteps()[i];
    double start = f.land_s;
    for (const double t : times) {
      if (t <= start + 1e-9 || t > f.lift_s + 1e-9) {
        continue;
      }
      const double mid = 0.5 * (start + t);
      const bool both = plan_.stance(LegSide::kLeft, mid) != nullptr &&
                        plan_.stance(LegSide::kRight, mid) != nullptr;
      pieces_of_step_[i].push_back(static_cast<int>(pieces_.size()));
      pieces_.push_back({i, start, t, variables_, both});
      variables_ += kCoeffs;
      start = t;
    }
  }
}

int WalkingPatternGenerator::piece_at(std::size_t footstep, double t_s) const {
  for (const int p : pieces_of_step_[footstep]) {
    const Piece& pc = pieces_[static_cast<std::size_t>(p)];
    if (t_s >= pc.t0_s - 1e-12 && t_s <= pc.t1_s + 1e-12) {
      return p;
    }
  }
  return -1;
}

double WalkingPatternGenerator::share(std::size_t footstep, double t_s) const {
  const auto& steps = plan_.footsteps();
  const Footstep& f = steps[footstep];
  if (t_s < f.land_s || t_s > f.lift_s) {
    return 0.0;
  }
  const Footstep* other = nullptr;
  for (const Footstep& g : steps) {
    if (g.side != f.side && t_s >= g.land_s && t_s <= g.lift_s) {
      other = &g;
    }
  }
  if (other == nullptr) {
    return 1.0;
  }
  if (t_s < plan_.walk_start_s()) {  // initial: 1/2 each, then all onto the left foot
    const double left = 0.5 + 0.5 * smoothstep(t_s / plan_.walk_start_s());
    return f.side == LegSide::kLeft ? left : 1.0 - left;
  }
  if (t_s >= plan_.walk_end_s()) {  // stopping: the last landed foot takes 1/2
    const double u = (t_s - plan_.walk_end_s()) / plan_.gait().final_double_support_s;
    const double newest = 0.5 * smoothstep(u);
    return f.land_s >= other->land_s ? newest : 1.0 - newest;
  }
  const Footstep& newer = f.land_s >= other->land_s ? f : *other;
  const double landing = smoothstep((t_s - newer.land_s) / plan_.gait().double_support_s);
  return &newer == &f ? landing : 1.0 - landing;
}

Eigen::Vector3d WalkingPatternGenerator::piece_zmp(std::size_t piece, int axis, double t_s) const {
  const Piece& p = pieces_[piece];
  return basis(t_s, p.t0_s, p.t1_s - p.t0_s) *
         coeffs_[static_cast<std::size_t>(axis)].segment<kCoeffs>(p.var);
}

void WalkingPatternGenerator::solve_axis(int axis) {
  const RobotParams& robot = plan_.robot();
  const double h = params_.sample_period_s;
  const double zc = robot.com_height_m;
  const double w = std::sqrt(robot.gravity_mps2 / zc);
  const double mg = robot.mass_kg * robot.gravity_mps2;
  const double fcom = mg / zc;  // F_COM = fcom (c - z)
  const auto samples = static_cast<int>(std::ceil(plan_.duration_s() / h));
  const int n = variables_;
  const auto& steps = plan_.footsteps();
  const double lo_off = axis == 0 ? -robot.foot_heel_m : -params_.foot_half_width_m;
  const double hi_off = axis == 0 ? robot.foot_toe_m : params_.foot_half_width_m;

  const Eigen::Vector2d start_xy = 0.5 * (steps[0].xy_m + steps[1].xy_m);
  const Footstep* last_l = plan_.stance(LegSide::kLeft, plan_.duration_s());
  const Footstep* last_r = plan_.stance(LegSide::kRight, plan_.duration_s());
  const Eigen::Vector2d end_xy = 0.5 * (last_l->xy_m + last_r->xy_m);

  // ZMP rows (global z_k = zrow_k theta) and the cost's per-foot terms.
  struct Bound {
    int piece;
    double t, lo, hi;
  };
  std::vector<Bound> bounds;
  Eigen::MatrixXd zrows = Eigen::MatrixXd::Zero(samples + 1, n);
  qp::Matrix hess = qp::Matrix::Zero(n, n);
  qp::Vector grad = qp::Vector::Zero(n);
  double constant = 0;  // the cost's terms that do not depend on the coefficients
  const double wg = std::sqrt((1.0 - params_.lambda) * h) * mg;
  const double wa = std::sqrt(params_.epsilon * h);
  for (int k = 0; k <= samples; ++k) {
    const double t = std::min(k * h, plan_.duration_s());
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const int p = piece_at(i, t);
      if (p < 0) {
        continue;
      }
      const Piece& pc = pieces_[static_cast<std::size_t>(p)];
      const Eigen::Matrix<double, 3, kCoeffs> bas = basis(t, pc.t0_s, pc.t1_s - pc.t0_s);
      const double sigma = share(i, t);
      zrows.block<1, kCoeffs>(k, pc.var) += sigma * bas.row(0);
      const double ankle = steps[i].xy_m(axis);
      // Ankle torque (wg sigma)(z_i - a_i); ZMP acceleration in double support.
      const Eigen::Matrix<double, 1, kCoeffs> gr = wg * sigma * bas.row(0);
      hess.block<kCoeffs, kCoeffs>(pc.var, pc.var) += 2.0 * gr.transpose() * gr;
      grad.segment<kCoeffs>(pc.var) -= 2.0 * gr.transpose() * (wg * sigma * ankle);
      constant += (wg * sigma * ankle) * (wg * sigma * ankle);
      if (pc.double_support) {
        const Eigen::Matrix<double, 1, kCoeffs> ar = wa * bas.row(2);
        hess.block<kCoeffs, kCoeffs>(pc.var, pc.var) += 2.0 * ar.transpose() * ar;
      }
      bounds.push_back({p, t, ankle + lo_off, ankle + hi_off});
    }
  }
  // LIPM through its stable split (the direct recursion grows like exp(w t)): the divergent
  // component xi = c + c_dot / w runs backwards, xi_k = e xi_{k+1} + (1 - e) (z_k + z_{k+1})/2
  // (the ZMP held after the end), and the COM forwards, c_{k+1} = e c_k + (1 - e)(xi_k +
  // xi_{k+1})/2, e = exp(-w h) (trapezoidal inputs: second order in h).
  const double e = std::exp(-w * h);
  Eigen::MatrixXd xi(samples + 1, n);
  xi.row(samples) = zrows.row(samples);
  for (int k = samples; k-- > 0;) {
    xi.row(k) = e * xi.row(k + 1) + (0.5 * (1.0 - e)) * (zrows.row(k) + zrows.row(k + 1));
  }
  Eigen::MatrixXd com(samples + 1, n);  // COM = com theta + c0 (the start is fixed)
  com.row(0).setZero();
  for (int k = 0; k < samples; ++k) {
    com.row(k + 1) = e * com.row(k) + (0.5 * (1.0 - e)) * (xi.row(k) + xi.row(k + 1));
  }
  Eigen::VectorXd com_const(samples + 1);
  for (int k = 0; k <= samples; ++k) {
    com_const(k) = std::pow(e, k) * start_xy(axis);
  }
  const double wf = std::sqrt(params_.lambda * h) * fcom;
  const Eigen::MatrixXd jf = wf * (com - zrows);
  const Eigen::VectorXd df = wf * com_const;
  hess += 2.0 * jf.transpose() * jf;
  grad += 2.0 * jf.transpose() * df;
  hess += 1e-9 * qp::Matrix::Identity(n, n);  // only regularises

  // Equalities: C^2 continuity per foot; at rest at the start (xi_0 = c_0) and at the end
  // (c_K = z_K = between the feet).
  int junctions = 0;
  for (const auto& ps : pieces_of_step_) {
    junctions += ps.empty() ? 0 : static_cast<int>(ps.size()) - 1;
  }
  const int eq = 3 * junctions + 3;
  const auto ineq = static_cast<int>(bounds.size());
  qp::Problem problem = qp::make_problem({n, eq, ineq});
  problem.g = grad;
  int row = 0;
  for (const auto& ps : pieces_of_step_) {
    for (std::size_t j = 0; j + 1 < ps.size(); ++j) {
      const Piece& p = pieces_[static_cast<std::size_t>(ps[j])];
      const Piece& q = pieces_[static_cast<std::size_t>(ps[j + 1])];
      const auto bp = basis(p.t1_s, p.t0_s, p.t1_s - p.t0_s);
      const auto bq = basis(q.t0_s, q.t0_s, q.t1_s - q.t0_s);
      for (int d = 0; d < 3; ++d) {
        problem.A_eq.block<1, kCoeffs>(row, p.var) = bp.row(d);
        problem.A_eq.block<1, kCoeffs>(row, q.var) = -bq.row(d);
        problem.b_eq(row++) = 0.0;
      }
    }
  }
  problem.A_eq.row(row) = xi.row(0);
  problem.b_eq(row++) = start_xy(axis);
  problem.A_eq.row(row) = com.row(samples);
  problem.b_eq(row++) = end_xy(axis) - com_const(samples);
  problem.A_eq.row(row) = zrows.row(samples);
  problem.b_eq(row++) = end_xy(axis);
  for (int r = 0; r < ineq; ++r) {
    const Bound& bd = bounds[static_cast<std::size_t>(r)];
    const Piece& pc = pieces_[static_cast<std::size_t>(bd.piece)];
    problem.A.block<1, kCoeffs>(r, pc.var) = basis(bd.t, pc.t0_s, pc.t1_s - pc.t0_s).row(0);
    problem.lower(r) = bd.lo;
    problem.upper(r) = bd.hi;
  }
  const qp::Solution sol = qp::solve(hess, problem);
  if (sol.report.status != qp::Status::kOptimal) {
    throw GaitError(std::string("WPG: the pattern QP is not solved: ") +
                    qp::to_string(sol.report.status));
  }
  const auto ax = static_cast<std::size_t>(axis);
  coeffs_[ax] = sol.x;
  report_.qp_iterations[ax] = sol.report.iterations;
  report_.cost[ax] = sol.report.objective + constant + df.squaredNorm();
  report_.samples = samples + 1;
  // The pattern's COM, sampled.
  const Eigen::VectorXd c = com * sol.x + com_const;
  com_[ax].assign(c.data(), c.data() + c.size());
}

Eigen::Vector2d WalkingPatternGenerator::global_zmp_m(double t_s) const {
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < plan_.footsteps().size(); ++i) {
    const int p = piece_at(i, t_s);
    if (p < 0) {
      continue;
    }
    const double sigma = share(i, t_s);
    for (int axis = 0; axis < 2; ++axis) {
      if (coeffs_[static_cast<std::size_t>(axis)].size() > 0) {
        z(axis) += sigma * piece_zmp(static_cast<std::size_t>(p), axis, t_s)(0);
      }
    }
  }
  return z;
}

Eigen::Vector3d WalkingPatternGenerator::com_m(double t_s) const {
  const double u = std::clamp(t_s, 0.0, plan_.duration_s()) / params_.sample_period_s;
  const auto i = static_cast<std::size_t>(u);
  Eigen::Vector3d c(0, 0, plan_.robot().com_height_m);
  for (std::size_t ax = 0; ax < 2; ++ax) {
    const auto& s = com_[ax];
    const std::size_t j = std::min(i, s.size() - 1);
    const std::size_t k = std::min(j + 1, s.size() - 1);
    const double f = u - static_cast<double>(i);
    c(static_cast<Eigen::Index>(ax)) = (1 - f) * s[j] + f * s[k];
  }
  return c;
}

std::optional<FootTarget> WalkingPatternGenerator::target(LegSide side, double t_s) const {
  const auto& steps = plan_.footsteps();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].side != side || t_s < steps[i].land_s || t_s > steps[i].lift_s) {
      continue;
    }
    const int p = piece_at(i, t_s);
    const double sigma = share(i, t_s);
    if (p < 0 || !(sigma > 0)) {
      return std::nullopt;
    }
    const RobotParams& robot = plan_.robot();
    const double fcom = robot.mass_kg * robot.gravity_mps2 / robot.com_height_m;
    const Eigen::Vector2d horizontal = fcom * (com_m(t_s).head<2>() - global_zmp_m(t_s));
    FootTarget f;
    f.share = sigma;
    f.force_N << sigma * horizontal, sigma * robot.mass_kg * robot.gravity_mps2;
    f.zmp_m << piece_zmp(static_cast<std::size_t>(p), 0, t_s)(0),
        piece_zmp(static_cast<std::size_t>(p), 1, t_s)(0);
    return f;
  }
  return std::nullopt;
}

}  // namespace plantar::gait
