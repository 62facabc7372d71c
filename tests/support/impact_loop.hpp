// The seed-002 closed loop for tests and the impact experiment: the simulated Panda with a soft
// object, the impact controller, and a noisy (optionally delayed) force sensor, stepped at the
// control rate; plus the ArmState (M, h, J, J_dot q_dot) of a configuration and a pose-IK helper.
#pragma once

#include <algorithm>
#include <optional>
#include <random>
#include <stdexcept>

#include <plantar/mpc/impact_controller.hpp>

#include "plantar/sim/panda_contact_plant.hpp"

namespace plantar::test {

inline mpc::ArmState arm_state(const sim::PandaDynamics& model, const sim::PandaVector& q,
                               const sim::PandaVector& qd) {
  mpc::ArmState s;
  Pose3<double> pose;
  s.M = model.mass_matrix(q);
  s.h = model.bias_forces(q, qd);
  model.tool_kinematics(q, qd, pose, s.J, s.jdot_qdot);
  s.normal = Eigen::Vector3d(0, 0, -1);
  return s;
}

// The configuration with the tool at `position`, pointing down as in the ready pose.
inline sim::PandaVector pose_at(const sim::PandaDynamics& model, const Eigen::Vector3d& position) {
  Pose3<double> target = model.chain().forward(sim::panda_ready_pose());
  target.translation() = position;
  const IkResult<double, 7> ik = solve_ik_pose(model.chain(), target, sim::panda_ready_pose());
  if (!ik.converged) {
    throw std::runtime_error("pose_at: no IK solution");
  }
  return ik.q;
}

struct SoftObject {
  double stiffness_N_per_m = 0;
  double damping_Ns_per_m = 0;
  Eigen::Vector3d surface_point_m = Eigen::Vector3d::Zero();
  double force_noise_sigma_N = 0;
  unsigned seed = 1;
};

class ImpactLoop {
 public:
  // mismatch (issue 26): other contact laws, the object's mass, a force-sensor delay.
  ImpactLoop(const sim::PandaParams& params, const SoftObject& object,
             const mpc::ImpactControllerConfig& config, const sim::PandaVector& q0,
             const sim::ContactMismatch& mismatch = {})
      : limits_(params.limits),
        plant_(params, plant_object(object, mismatch), q0, sim::PandaVector::Zero()),
        controller_(params.dynamics(), params.limits, config, q0,
                    params.dynamics().chain().forward(q0)),
        rng_(object.seed),
        noise_(0.0, object.force_noise_sigma_N),
        dt_s_(config.dt_s) {}

  // One control cycle; velocity: an external reference along n (nullopt: the controller's own).
  const mpc::ControllerOutput& cycle(std::optional<double> velocity = std::nullopt) {
    measured_force_N_ = plant_.sensed_force_N() + noise_(rng_);
    const mpc::ControllerOutput& out =
        velocity
            ? controller_.step_with_velocity(plant_.q(), plant_.qd(), measured_force_N_, *velocity)
            : controller_.step(plant_.q(), plant_.qd(), measured_force_N_);
    plant_.set_torques(out.tau);
    track_limits(out.tau);
    plant_.advance(dt_s_);
    return out;
  }

  sim::PandaContactPlant& plant() { return plant_; }
  mpc::ImpactController& controller() { return controller_; }
  double measured_force_N() const { return measured_force_N_; }
  double max_limit_ratio() const { return max_ratio_; }
  // [q_dot, q_ddot, tau] ratios |value| / limit of the last cycle (largest over the joints).
  const Eigen::Vector3d& last_ratios() const { return last_ratios_; }

 private:
  static sim::SoftObjectParams plant_object(const SoftObject& o,
                                            const sim::ContactMismatch& mismatch) {
    sim::SoftObjectParams p;
    p.stiffness_N_per_m = o.stiffness_N_per_m;
    p.damping_Ns_per_m = o.damping_Ns_per_m;
    p.surface_point_m = o.surface_point_m;
    p.mismatch = mismatch;
    return p;
  }

  // Velocity and acceleration of the plant at the start of the cycle (with the new torques),
  // and the commanded torques.
  void track_limits(const sim::PandaVector& tau) {
    const sim::PandaVector qd = plant_.qd();
    const sim::PandaVector qdd = plant_.qdd();
    last_ratios_ = {qd.cwiseAbs().cwiseQuotient(limits_.qd_max_rad_s).maxCoeff(),
                    qdd.cwiseAbs().cwiseQuotient(limits_.qdd_max_rad_s2).maxCoeff(),
                    tau.cwiseAbs().cwiseQuotient(limits_.tau_max_Nm).maxCoeff()};
    max_ratio_ = std::max(max_ratio_, last_ratios_.maxCoeff());
  }

  sim::PandaLimits limits_;
  sim::PandaContactPlant plant_;
  mpc::ImpactController controller_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_;
  double dt_s_;
  double measured_force_N_ = 0.0;
  double max_ratio_ = 0.0;
  Eigen::Vector3d last_ratios_ = Eigen::Vector3d::Zero();
};

}  // namespace plantar::test
