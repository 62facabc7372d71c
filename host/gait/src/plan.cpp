#include "plantar/gait/plan.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace plantar::gait {
namespace {

constexpr double kTailS = 3.0;  // ZMP held after the end so the backward DCM has settled

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw GaitError("gait plan: " + what);
  }
}

}  // namespace

const char* to_string(GaitPhase phase) {
  switch (phase) {
    case GaitPhase::kInitialDoubleSupport:
      return "initial double support";
    case GaitPhase::kSingleSupport:
      return "single support";
    case GaitPhase::kDoubleSupport:
      return "double support";
    case GaitPhase::kStopping:
      return "stopping";
    case GaitPhase::kDone:
      return "done";
  }
  return "?";
}

GaitPlan::GaitPlan(const GaitParams& gait, const RobotParams& robot, double sample_period_s)
    : gait_(gait), robot_(robot), sample_period_s_(sample_period_s) {
  require(gait.steps >= 2, "steps must be >= 2");
  require(gait.step_length_m >= 0 && std::isfinite(gait.step_length_m), "bad step_length_m");
  require(gait.step_width_m > 0 && std::isfinite(gait.step_width_m), "bad step_width_m");
  require(gait.single_support_s > 0 && gait.double_support_s > 0 &&
              gait.initial_double_support_s > 0 && gait.final_double_support_s > 0,
          "phase durations must be > 0");
  require(robot.com_height_m > 0 && robot.gravity_mps2 > 0, "bad COM height or gravity");
  require(sample_period_s > 0 && sample_period_s < gait.double_support_s, "bad sample period");
  build_footsteps();
  build_zmp_segments();
  build_com_samples(sample_period_s);
}

void GaitPlan::build_footsteps() {
  const double half = 0.5 * gait_.step_width_m;
  const double period = gait_.single_support_s + gait_.double_support_s;
  walk_start_s_ = gait_.initial_double_support_s;
  footsteps_.push_back({LegSide::kLeft, {0.0, half}, 0.0, 0.0});
  footsteps_.push_back({LegSide::kRight, {0.0, -half}, 0.0, 0.0});
  std::size_t last[2] = {0, 1};  // latest footstep of each foot
  for (int k = 0; k < gait_.steps; ++k) {
    const LegSide side = k % 2 == 0 ? LegSide::kRight : LegSide::kLeft;
    const double lift = walk_start_s_ + k * period;
    const double land = lift + gait_.single_support_s;
    const int advance = k + 1 < gait_.steps ? k + 1 : k;  // the last one stops beside
    const double y = side == LegSide::kLeft ? half : -half;
    footsteps_[last[leg_index(side)]].lift_s = lift;
    footsteps_.push_back({side, {advance * gait_.step_length_m, y}, land, 0.0});
    last[leg_index(side)] = footsteps_.size() - 1;
    walk_end_s_ = land;
  }
  duration_s_ = walk_end_s_ + gait_.final_double_support_s;
  footsteps_[last[0]].lift_s = duration_s_;
  footsteps_[last[1]].lift_s = duration_s_;
}

void GaitPlan::build_zmp_segments() {
  const double t0 = gait_.initial_double_support_s;
  const Eigen::Vector2d mid0 = 0.5 * (footsteps_[0].xy_m + footsteps_[1].xy_m);
  zmp_.push_back({0.0, 0.5 * t0, mid0, mid0});
  zmp_.push_back({0.5 * t0, t0, mid0, footsteps_[0].xy_m});  // onto the left: right swings first
  for (std::size_t i = 2; i < footsteps_.size(); ++i) {
    const Footstep& landed = footsteps_[i];
    const Footstep* support = stance(other_leg(landed.side), landed.land_s - 1e-9);
    const Eigen::Vector2d from = support->xy_m;
    const double lift = landed.land_s - gait_.single_support_s;
    zmp_.push_back({lift, landed.land_s, from, from});
    const bool last = i + 1 == footsteps_.size();
    const Eigen::Vector2d to = last ? Eigen::Vector2d(0.5 * (from + landed.xy_m)) : landed.xy_m;
    zmp_.push_back({landed.land_s, landed.land_s + gait_.double_support_s, from, to});
  }
  const ZmpSegment& end = zmp_.back();
  zmp_.push_back({end.t1_s, duration_s_ + kTailS, end.z1_m, end.z1_m});
}

Eigen::Vector2d GaitPlan::zmp_at(double t_s) const {
  for (const ZmpSegment& s : zmp_) {
    if (t_s <= s.t1_s) {
      const double u = std::clamp((t_s - s.t0_s) / (s.t1_s - s.t0_s), 0.0, 1.0);
      return s.z0_m + u * (s.z1_m - s.z0_m);
    }
  }
  return zmp_.back().z1_m;
}

void GaitPlan::build_com_samples(double dt) {
  const double tc = std::sqrt(robot_.com_height_m / robot_.gravity_mps2);
  // Backward: DCM at every segment start. The robot starts at rest (xi(0) = c(0)): the first,
  // held ZMP is moved so that it is (an anticipatory shift away from the first stance foot, a
  // fixed point found in a few passes since each pass shrinks the error by exp(-t/T_c)).
  std::vector<Eigen::Vector2d> xi_start(zmp_.size());
  const Eigen::Vector2d c0 = zmp_.front().z0_m;
  for (int pass = 0; pass < 20; ++pass) {
    Eigen::Vector2d xi_end = zmp_.back().z1_m;
    for (std::size_t k = zmp_.size(); k-- > 0;) {
      const ZmpSegment& s = zmp_[k];
      const double len = s.t1_s - s.t0_s;
      const Eigen::Vector2d slope = (s.z1_m - s.z0_m) / len;
      xi_start[k] = s.z0_m + tc * slope + (xi_end - s.z1_m - tc * slope) * std::exp(-len / tc);
      xi_end = xi_start[k];
    }
    const double decay = std::exp(-(zmp_[0].t1_s - zmp_[0].t0_s) / tc);
    const Eigen::Vector2d held = (c0 - xi_start[1] * decay) / (1.0 - decay);
    zmp_[0].z0_m = zmp_[0].z1_m = zmp_[1].z0_m = held;
  }
  const auto xi_at = [&](double t) {
    std::size_t k = 0;
    while (k + 1 < zmp_.size() && t > zmp_[k].t1_s) {
      ++k;
    }
    const ZmpSegment& s = zmp_[k];
    const double len = s.t1_s - s.t0_s;
    const Eigen::Vector2d slope = (s.z1_m - s.z0_m) / len;
    const double tau = std::clamp(t - s.t0_s, 0.0, len);
    const Eigen::Vector2d xi1 = k + 1 < zmp_.size() ? xi_start[k + 1] : Eigen::Vector2d(s.z1_m);
    return Eigen::Vector2d(s.z0_m + slope * tau + tc * slope +
                           (xi1 - s.z1_m - tc * slope) * std::exp((tau - len) / tc));
  };
  // Forward: c_dot = (xi - c)/T_c by RK4, from rest at the first ZMP.
  Eigen::Vector2d c = c0;
  const auto n = static_cast<std::size_t>(std::ceil(duration_s_ / dt)) + 1;
  samples_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const Eigen::Vector2d z = zmp_at(t);
    ComReference r;
    r.position_m << c, robot_.com_height_m;
    r.velocity_mps << (xi_at(t) - c) / tc, 0.0;
    r.acceleration_mps2 << (c - z) / (tc * tc), 0.0;
    r.zmp_m = z;
    samples_.push_back(r);
    const auto f = [&](double s, const Eigen::Vector2d& x) {
      return Eigen::Vector2d((xi_at(s) - x) / tc);
    };
    const Eigen::Vector2d k1 = f(t, c);
    const Eigen::Vector2d k2 = f(t + 0.5 * dt, c + 0.5 * dt * k1);
    const Eigen::Vector2d k3 = f(t + 0.5 * dt, c + 0.5 * dt * k2);
    const Eigen::Vector2d k4 = f(t + dt, c + dt * k3);
    c += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
}

ComReference GaitPlan::com(double t_s) const {
  if (!(t_s > 0)) {
    return samples_.front();
  }
  const double u = t_s / sample_period_s_;
  const auto i = static_cast<std::size_t>(u);
  if (i + 1 >= samples_.size()) {
    return samples_.back();
  }
  const double w = u - static_cast<double>(i);
  const ComReference& a = samples_[i];
  const ComReference& b = samples_[i + 1];
  ComReference r;
  r.position_m = (1 - w) * a.position_m + w * b.position_m;
  r.velocity_mps = (1 - w) * a.velocity_mps + w * b.velocity_mps;
  r.acceleration_mps2 = (1 - w) * a.acceleration_mps2 + w * b.acceleration_mps2;
  r.zmp_m = (1 - w) * a.zmp_m + w * b.zmp_m;
  return r;
}

const Footstep* GaitPlan::stance(LegSide side, double t_s) const {
  const Footstep* found = nullptr;
  for (const Footstep& f : footsteps_) {
    if (f.side == side && t_s >= f.land_s && t_s < f.lift_s) {
      found = &f;
    }
  }
  if (found == nullptr && t_s >= duration_s_) {  // after the end: the last placements
    for (const Footstep& f : footsteps_) {
      if (f.side == side) {
        found = &f;
      }
    }
  }
  return found;
}

std::optional<SwingPhase> GaitPlan::swing(LegSide side, double t_s) const {
  const Footstep* previous = nullptr;
  for (const Footstep& f : footsteps_) {
    if (f.side != side) {
      continue;
    }
    if (previous != nullptr && t_s >= previous->lift_s && t_s < f.land_s) {
      return SwingPhase{side, previous, &f, previous->lift_s, f.land_s};
    }
    previous = &f;
  }
  return std::nullopt;
}

GaitPhase GaitPlan::phase(double t_s) const {
  if (t_s < walk_start_s_) {
    return GaitPhase::kInitialDoubleSupport;
  }
  if (t_s >= duration_s_) {
    return GaitPhase::kDone;
  }
  if (t_s >= walk_end_s_) {
    return GaitPhase::kStopping;
  }
  const bool both =
      stance(LegSide::kLeft, t_s) != nullptr && stance(LegSide::kRight, t_s) != nullptr;
  return both ? GaitPhase::kDoubleSupport : GaitPhase::kSingleSupport;
}

std::optional<double> orbital_energy_step_length(double exchange_position_m, double e_before,
                                                 double e_after, double com_height_m,
                                                 double gravity_mps2) {
  if (!std::isfinite(exchange_position_m) || !std::isfinite(e_before) || !std::isfinite(e_after) ||
      !(com_height_m > 0) || !(gravity_mps2 > 0)) {
    return std::nullopt;
  }
  const double c = com_height_m * (e_after - e_before) / gravity_mps2;
  const double disc = exchange_position_m * exchange_position_m - 2.0 * c;
  if (disc < 0) {
    return std::nullopt;
  }
  return exchange_position_m + std::sqrt(disc);
}

}  // namespace plantar::gait
