// The impact-aware controller of seed 002 (Alg. 1), one step per control cycle (1 kHz):
//
//   1. update the material model by RLS (eq. 19-21) while in contact,
//   2. discretise the deformation dynamics (eq. 6) with the estimate and the effective mass,
//   3. contact-space bounds (eq. 9-13) at the current state,
//   4. plan the penetration (eq. 14): the largest safe pre-impact velocity z_dot_1*,
//   5. task-space QP: before contact track z_dot_1* along the normal; after contact (measured
//      force >= contact_threshold) an admittance law v_ref = (f_des - f) / D tracks f_des,
//   6. joint torques.
// If the bounds or the MPC fail (singular Jacobian, infeasible plan, bad model), the velocity
// reference becomes a deceleration (fallback) and the status says why; non-finite sensor data
// is rejected (the previous torques are held) and reported, never propagated.
//
// The deformation state s = [z, z_dot] comes from forward kinematics: z = n.(p - p_contact),
// with p_contact the tool position when contact was detected (the seed's reference x).
#pragma once

#include <cstdint>

#include <plantar/common/rls.hpp>
#include <plantar/mpc/contact_bounds.hpp>
#include <plantar/mpc/impact_mpc.hpp>
#include <plantar/mpc/task_controller.hpp>

namespace plantar::mpc {

// Contact detection and the deformation state relative to the detected contact point.
class ContactTracker {
 public:
  explicit ContactTracker(double threshold_N) : threshold_N_(threshold_N) {}
  // Returns true on the cycle contact is first detected. Contact ends when the force falls
  // below half the threshold with the tool back above the contact point.
  bool update(const Eigen::Vector3d& tool_m, const Eigen::Vector3d& normal, double z_dot_mps,
              double force_N);
  bool in_contact() const { return in_contact_; }
  KvState<double> state() const { return {z_m_, z_dot_mps_}; }
  const Eigen::Vector3d& contact_point() const { return contact_point_; }

 private:
  double threshold_N_;
  bool in_contact_ = false;
  Eigen::Vector3d contact_point_ = Eigen::Vector3d::Zero();
  double z_m_ = 0.0;
  double z_dot_mps_ = 0.0;
};

enum class ApproachMode : std::uint8_t {
  kMpcBound,  // track the MPC's safe pre-impact velocity (the seed's controller)
  kSlowDown,  // baseline: slow down towards a known surface, v = min(cruise, touch + k d)
};

struct BaselineApproach {
  double cruise_mps = 0.5;
  double touch_mps = 0.05;
  double slope_per_s = 2.0;
  Eigen::Vector3d surface_point_m = Eigen::Vector3d::Zero();  // nominal top face
};

struct ImpactControllerConfig {
  double dt_s = 1e-3;
  ImpactMpcConfig mpc;
  ContactBoundsSettings bounds;
  TaskGains gains;
  double contact_threshold_N = 2.0;
  double desired_force_N = 60.0;
  double admittance_damping_Ns_per_m = 140.0;
  double fallback_deceleration_mps2 = 2.0;
  // The MPC plans with this fraction of the acceleration limits: the contact-space bounds are
  // taken constant over the 0.5 s preview, while the arm's real capacity changes as it moves.
  double plan_acceleration_margin = 1.0;
  // Bounds without the velocity terms (C q_dot, J_dot q_dot): those of the arm at rest, where
  // the planned penetration ends, instead of those of the current (fast) state.
  bool plan_at_rest = false;
  bool online_learning = true;
  RlsConfig<double> rls;
  double prior_stiffness_N_per_m = 1000.0;  // used until the RLS has an estimate
  double prior_damping_Ns_per_m = 10.0;
  ApproachMode approach = ApproachMode::kMpcBound;
  BaselineApproach baseline;
  Eigen::Vector3d normal = Eigen::Vector3d(0, 0, -1);
};

enum class ControlPhase : std::uint8_t { kApproach, kContact };

enum class ControllerStatus : std::uint8_t {
  kOk,
  kFallback,   // bounds or MPC failed: decelerating (see bounds_status, mpc_status)
  kBadSensor,  // non-finite q, q_dot or force: previous torques held
  kSaturated,  // the task QP could not keep every limit: torques clamped
};

const char* to_string(ControllerStatus status);

struct ControllerOutput {
  Vector7 tau = Vector7::Zero();
  ControlPhase phase = ControlPhase::kApproach;
  ControllerStatus status = ControllerStatus::kOk;
  BoundsStatus bounds_status = BoundsStatus::kOk;
  MpcStatus mpc_status = MpcStatus::kOk;
  bool contact_detected_now = false;
  double velocity_reference_mps = 0.0;
  double velocity_bound_mps = 0.0;  // z_dot_1* of the last successful plan
  double normal_velocity_mps = 0.0;
  double effective_mass_kg = 0.0;
  KelvinVoigtParams<double> material{};  // the model used this cycle
};

class ImpactController {
 public:
  // home: posture reference; hold: the tool pose whose position across n and orientation are
  // held (the start pose).
  ImpactController(const SerialArmDynamics<double, 7>& model, const JointLimits<double, 7>& limits,
                   const ImpactControllerConfig& config, const Vector7& home,
                   const Pose3<double>& hold);

  const ControllerOutput& step(const Vector7& q, const Vector7& qd, double measured_force_N);
  // The same cycle with an external velocity reference along n instead of the MPC bound or the
  // admittance (exploration and scripted impacts for learning); model, learning, bounds and
  // plan run as usual.
  const ControllerOutput& step_with_velocity(const Vector7& q, const Vector7& qd,
                                             double measured_force_N, double velocity_mps);
  // Continue from an RLS state learned before (e.g. the exploration phase).
  void set_learning_state(const KelvinVoigtRls<double>& rls) { rls_ = rls; }

  const ImpactMpc& mpc() const { return mpc_; }
  const ContactBoundsComputer& bounds() const { return bounds_; }
  const KelvinVoigtRls<double>& rls() const { return rls_; }
  const ContactTracker& tracker() const { return tracker_; }
  const ControllerOutput& output() const { return out_; }
  const TaskCommand& command() const { return *command_; }

 private:
  const ControllerOutput& run(const Vector7& q, const Vector7& qd, double measured_force_N,
                              const double* velocity_override);
  KelvinVoigtParams<double> material(double effective_mass_kg) const;
  double approach_velocity(const Pose3<double>& tool, double v_normal);

  SerialArmDynamics<double, 7> model_;
  ImpactControllerConfig config_;
  ContactBoundsComputer bounds_;
  ImpactMpc mpc_;
  TaskSpaceController task_;
  KelvinVoigtRls<double> rls_;
  ContactTracker tracker_;
  TaskReference reference_;
  const TaskCommand* command_ = nullptr;
  ControllerOutput out_;
  double velocity_bound_mps_ = 0.0;
};

}  // namespace plantar::mpc
