// Quasi-static SoftFoot simulator (seed 001 §III): the sagittal foot of common/softfoot_model.hpp
// pressed by a load W onto terrain made of flat-topped posts. It gives the equilibrium posture
// and every force: pad contacts (which bodies touch), pin reactions, Rolamite pair forces, the
// tendon tension and the guide's reactions. It is the ground truth for the estimator.
//
// Method: the posture minimises the potential energy
//   U(q) = Σ pin springs + Σ pair ligaments + ½ k_T (L(q) - L0)²₊ + Σ pad energies + W y_ankle
// over the 12 body poses q (maximal coordinates) subject to the joints (2 equations per pin and
// per Rolamite pair, the pair's symmetric rolling built into its equation) and the guide. The KKT
// equations ∇U + Gᵀλ = 0, g(q) = 0 are solved by SUNDIALS KINSOL (Newton with line search, dense
// direct linear solver, difference-quotient Jacobian of the analytic gradient). The multipliers λ
// are the joint forces. Pads are compliant (rubber, SoftFootContactParams) and frictionless, so
// the contact set needs no active-set iteration and each pad force is vertical through the pad
// centre: H-1 and H-2 of the paper hold exactly in the simulation, which makes it a fair ground
// truth for the estimator (whose model assumes them). SoftFootParams.contact_offset_x_m (issue 26)
// moves each pad's contact point along its body, off the centre the estimator assumes (H-3);
// SoftFootParams.pad_friction_coefficient gives the pads stick-slip friction on the posts (H-1).
//
// The load path (seed 001 §III): W pushes down on the ankle pin, about which the foot is free to
// pitch; a vertical guide (seed 001 §V) holds the ankle's x, its horizontal reaction is zero at
// equilibrium (every other force is vertical). Continuation: the zero-load posture is tilted about
// the ankle and lowered to where a rigid foot would rest on the terrain, then W is raised in
// solver.load_steps steps (a failed step is halved).
#pragma once

#include <array>
#include <vector>

#include "plantar/common/softfoot_model.hpp"
#include "plantar/sim/softfoot_params.hpp"

namespace plantar::sim {

// A flat-topped post: top at height top_m, spanning x_m ± half_width_m.
struct Post {
  double x_m = 0;
  double half_width_m = 0;
  double top_m = 0;
};

using Terrain = std::vector<Post>;

struct PadState {
  bool touching = false;
  int post = -1;             // the post under the pad (-1: none)
  double penetration_m = 0;  // > 0 when touching
  double force_N = 0;        // vertical, through the contact point (centre_m)
  double tangential_force_N = 0;  // horizontal, on the pad: friction (0 when frictionless)
  softfoot::Vec2 centre_m = softfoot::Vec2::Zero();  // contact point: the pad centre unless
                                                     // params.contact_offset_x_m shifts it
};

struct SoftFootEquilibrium {
  softfoot::Poses poses{};
  std::array<PadState, softfoot::kPadCount> pads{};
  // Force on body_b from body_a: at the pin axis, or at the pair's rolling contact point.
  std::array<softfoot::Vec2, softfoot::kPinCount> pin_force_N{};
  std::array<softfoot::Vec2, softfoot::kPairCount> pair_force_N{};
  double tendon_tension_N = 0;
  double load_N = 0;
  double guide_force_x_N = 0;  // on p at the ankle (zero whenever every force is vertical)
  double hold_force_y_N = 0;   // zero_load() only: what holds the unloaded foot in place
  double hold_moment_Nm = 0;   // (zero: the unloaded foot needs no holding)
  int newton_iterations = 0;   // summed over the continuation
  double max_residual = 0;     // largest KKT row at the end (N, N·m / length scale, m / scale)

  softfoot::BodyAngles angles() const;
};

class SoftFootSimulator {
 public:
  // Solves the zero-load posture (throws std::runtime_error if it cannot).
  explicit SoftFootSimulator(const SoftFootParams& params);

  const SoftFootParams& params() const { return params_; }

  // The unloaded foot held in the guide at its design height (no terrain): spring and tendon
  // forces in balance, every external force zero.
  SoftFootEquilibrium zero_load() const;

  // Equilibrium under load_N > 0 on the terrain. Throws std::invalid_argument for a load <= 0 or
  // non-finite, std::runtime_error if no pad can reach the terrain or the solver fails.
  SoftFootEquilibrium solve(const Terrain& terrain, double load_N) const;

  // The potential energy at a posture (springs, tendon, pads, load), for independent checks.
  double potential_energy_J(const softfoot::Poses& poses, const Terrain& terrain,
                            double load_N) const;

 private:
  SoftFootParams params_;
  SoftFootEquilibrium zero_load_;  // solved once, by the constructor
};

}  // namespace plantar::sim
