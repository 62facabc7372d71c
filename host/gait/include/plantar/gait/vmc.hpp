// Virtual model control (seed 003 §4.1), the baseline the seed found wanting: a virtual
// spring-damper pulls the COM to its reference and another holds the posture,
//   F = m (a_ref + Kp (p_ref - p) + Kd (v_ref - v) + g z),   tau_b = Kp_R (Theta_ref - Theta) -
//   Kd_R omega,
// and the virtual wrench (F, tau_b) about the COM is shared among the stance feet by least
// squares over their forces and ankle moments (single support: one foot takes it, as far as a
// line foot can; double support: the seed's distribution between the legs, here the
// minimum-norm one). It does not know the contact limits (friction, unilateral force, ZMP in
// the foot): what it asks beyond them the ground does not give.
#pragma once

#include <array>

#include "plantar/common/biped.hpp"
#include "plantar/common/srb_dynamics.hpp"
#include "plantar/gait/params.hpp"
#include "plantar/gait/plan.hpp"
#include "plantar/gait/srb_mpc.hpp"

namespace plantar::gait {

class Vmc {
 public:
  Vmc(const VmcParams& params, const RobotParams& robot);
  // Stance wrenches (world) for state x (srb_state()) and the reference.
  std::array<AnkleWrench<double>, 2> wrenches(const SrbState<double>& x, const ComReference& ref,
                                              const std::array<MpcFoot, 2>& feet) const;

 private:
  VmcParams params_;
  RobotParams robot_;
};

}  // namespace plantar::gait
