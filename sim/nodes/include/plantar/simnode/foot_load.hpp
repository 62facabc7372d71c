// The simulated SoftFoot under a load that changes over time, as the IMU board's 13 chips see it:
// a load profile W(t) (piecewise linear, "t:W,t:W,..."), the quasi-static equilibrium of the foot
// (sim SoftFootSimulator) at a grid of loads on a fixed terrain, the body angles interpolated in
// W between grid points (W = 0: the unloaded foot in the air), and one motion source per IMU: its
// link's orientation Rz(heading) Ry(-(β_body + nominal mounting)) and rate. The chip models add
// their own mounting error, noise and bias; the board's firmware filters them. Between grid loads
// the posture is an interpolation, not an equilibrium: truth is what equilibrium() returns at a
// grid load (the profile's own loads are on the grid).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plantar/sim/imu_motion.hpp"
#include "plantar/sim/softfoot_simulator.hpp"

namespace plantar::simnode {

struct LoadPoint {
  double t_s = 0;
  double load_N = 0;
};

// "t:W,t:W,...": times strictly increasing from >= 0, loads >= 0 and finite. Before the first
// point the first load holds, after the last the last. Throws std::invalid_argument naming the
// item.
std::vector<LoadPoint> parse_load_profile(const std::string& text);

// The terrain of seed 001 §V's experiment: posts under heel and metacarpus (13 mm) and a
// 15 mm obstacle under fascia phalanx 3.
sim::Terrain experiment_terrain(const softfoot::SoftFootModel& model);

class FootLoadScenario {
 public:
  // Solves the equilibria at every multiple of step_N up to the profile's largest load and at each
  // of its loads. Throws what the simulator throws for a load it cannot carry.
  FootLoadScenario(const sim::SoftFootParams& params, sim::Terrain terrain,
                   std::vector<LoadPoint> profile, double step_N = 2.0);

  double load_N(double t_s) const;
  softfoot::BodyAngles angles(double t_s) const;
  // The solved equilibrium at the grid load nearest to load_N (zero load: the foot in the air).
  const sim::SoftFootEquilibrium& equilibrium(double load_N) const;
  // What each IMU measures: its link's motion (no linear acceleration: quasi-static), the foot
  // turned by heading_rad about the vertical. The sources refer to this scenario.
  std::vector<std::unique_ptr<sim::MotionSource>> imu_motions(double heading_rad) const;
  const softfoot::SoftFootModel& model() const { return params_.model; }
  const std::vector<LoadPoint>& profile() const { return profile_; }

 private:
  class ImuMotion;
  sim::SoftFootParams params_;
  std::vector<LoadPoint> profile_;
  std::vector<double> grid_N_;
  std::vector<sim::SoftFootEquilibrium> equilibria_;
  std::vector<softfoot::BodyAngles> grid_angles_;
};

}  // namespace plantar::simnode
