// The gait cycle of seed 003 §3.2 as a time-indexed plan: initial posture (double support while
// the COM moves over the first stance foot), cyclic walking (single support, then double
// support after every touch-down) and stopping (the last swing brings the feet side by side,
// a final double support brings the COM back between them).
//
// COM reference: the 3-D LIPM (seed §3.2) driven by a piecewise-linear ZMP reference (held at
// the stance ankle in single support, moved linearly between the ankles in double support).
// The bounded solution is found backwards through the divergent component xi = c + T_c c_dot
// (xi_dot = (xi - zmp)/T_c): on a segment with linear ZMP z(t) = z0 + z' t,
//   xi(t) = z(t) + T_c z' + (xi(T) - z(T) - T_c z') exp((t - T)/T_c),
// and the COM follows c_dot = (xi - c)/T_c forwards (stable), from rest.
//
// Foot placement by orbital energy (seed §3.2): orbital_energy_step_length() inverts
// x_f = z_c/(g s) (E2 - E1) + s/2 for the step s.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "plantar/common/biped.hpp"
#include "plantar/gait/params.hpp"

namespace plantar::gait {

enum class GaitPhase { kInitialDoubleSupport, kSingleSupport, kDoubleSupport, kStopping, kDone };
const char* to_string(GaitPhase phase);

// One placement of one foot, stance over [land_s, lift_s] (the first two: from t = 0; the last
// two: until the end).
struct Footstep {
  LegSide side = LegSide::kLeft;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  // ankle on the ground
  double land_s = 0;
  double lift_s = 0;
};

struct ComReference {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp_m = Eigen::Vector2d::Zero();
};

// A swing between two footsteps of the same foot.
struct SwingPhase {
  LegSide side = LegSide::kLeft;
  const Footstep* from = nullptr;
  const Footstep* to = nullptr;
  double lift_s = 0;
  double land_s = 0;
};

class GaitPlan {
 public:
  // Throws GaitError for inconsistent parameters.
  GaitPlan(const GaitParams& gait, const RobotParams& robot, double sample_period_s = 0.001);

  const std::vector<Footstep>& footsteps() const { return footsteps_; }
  double duration_s() const { return duration_s_; }
  double walk_start_s() const { return walk_start_s_; }  // first lift-off
  double walk_end_s() const { return walk_end_s_; }      // last touch-down
  GaitPhase phase(double t_s) const;
  // The footstep a foot stands on at t (nullopt while it swings).
  const Footstep* stance(LegSide side, double t_s) const;
  std::optional<SwingPhase> swing(LegSide side, double t_s) const;
  ComReference com(double t_s) const;
  const GaitParams& gait() const { return gait_; }
  const RobotParams& robot() const { return robot_; }

 private:
  void build_footsteps();
  void build_zmp_segments();
  void build_com_samples(double sample_period_s);
  Eigen::Vector2d zmp_at(double t_s) const;

  struct ZmpSegment {
    double t0_s, t1_s;
    Eigen::Vector2d z0_m, z1_m;
  };

  GaitParams gait_;
  RobotParams robot_;
  std::vector<Footstep> footsteps_;
  std::vector<ZmpSegment> zmp_;
  std::vector<ComReference> samples_;
  double sample_period_s_ = 0.001;
  double duration_s_ = 0;
  double walk_start_s_ = 0;
  double walk_end_s_ = 0;
};

// Seed §3.2: the step s that moves the orbital energy from e_before to e_after when support is
// exchanged with the COM x_f ahead of the old foot: s^2/2 - x_f s + z_c (E2 - E1)/g = 0, the
// root s > x_f (the new foot ahead of the COM). nullopt when no real step exists.
std::optional<double> orbital_energy_step_length(double exchange_position_m, double e_before,
                                                 double e_after, double com_height_m,
                                                 double gravity_mps2);

}  // namespace plantar::gait
