// SUNDIALS (CVODE) model of seed 003's biped walking (issue 10): a single rigid body (the
// trunk, mass m, inertia I_B about the COM) on two massless 4-DOF legs (biped.hpp) with line
// feet on flat ground (z = 0).
//
//  * Trunk: m v_dot = sum f_i + m g + f_push,
//           I_B w_dot + w x I_B w = R^T sum (r_i x f_i + a_i m_ai + m_yaw,i z),
//           q_dot = q (x) (0, w)/2  (w in the body frame).
//  * Stance leg (foot pinned where it touched down): the joint angles follow from the trunk pose
//    by analytic IK (knee forward), the leg is massless, so the joint torques set the ground
//    wrench through the static map tau = -J^T (f, m_a a) (biped.hpp). The ground only gives
//    what contact allows, which is where a controller that ignores its constraints loses:
//    f_z >= 0 (else no wrench: the foot unloads), |f_xy| <= mu f_z (else the tangential force
//    is scaled onto the cone: the foot slips), the ZMP -m_a/f_z inside [-heel, toe] (else m_a is
//    clipped: the foot tips about its edge). The foot cannot take a moment about its x axis
//    (seed §2.3 model 3); yaw is held by a passive spring-damper limited by friction
//    (m_yaw <= mu f_z yaw_friction_radius, there is no hip yaw joint to control it).
//    Simplification: a slipping or tipping foot stays pinned (its force is what is limited).
//  * Swing leg: the joint angles are states with the actuators' reflected rotor inertia
//    (J_m N^2) and output viscous friction, I_a q_ddot = tau - b q_dot; the massless links put
//    no load on the trunk. Touch-down is a CVODE root: the swing ankle reaching z = 0 going down
//    (armed once the foot has risen above arm_height_m). Lift-off is commanded (lift()).
// Torques and the push are held over each advance() (zero-order hold, the 1 kHz controller).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plantar/common/biped.hpp"

namespace plantar::sim {

struct WalkingBodyParams {
  double mass_kg = 40;
  Eigen::Vector3d inertia_diag_kgm2 = Eigen::Vector3d(3.9, 3.5, 0.75);
  Leg4Geometry<double> leg;
  double gravity_mps2 = 9.81;
  double friction_coefficient = 0.6;
  double foot_heel_m = 0.08;           // ankle to heel, along the foot's x axis
  double foot_toe_m = 0.12;            // ankle to toe
  double joint_armature_kgm2 = 0.194;  // J_m N^2 = 1.5e-4 * 36^2 (DESIGN.md §6)
  double joint_damping_Nms_per_rad = 0.8;
  double yaw_stiffness_Nm_per_rad = 200;
  double yaw_damping_Nms_per_rad = 20;
  double yaw_friction_radius_m = 0.05;
  double arm_height_m = 0.01;
  double relative_tolerance = 1e-7;
};

struct WalkingBodyState {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body in world
  Eigen::Vector3d omega_body_rad_s = Eigen::Vector3d::Zero();
};

// What the ground gave a stance foot over the last evaluation, and which limit cut it.
struct FootContactReport {
  bool stance = false;
  AnkleWrench<double> wrench_world;  // force world, moment about the ankle axis
  Eigen::Vector3d ankle_axis_world = Eigen::Vector3d::UnitY();
  bool unloaded = false;  // commanded f_z <= 0
  bool slipped = false;   // commanded force outside the friction cone
  bool tipped = false;    // commanded ZMP outside the foot
  bool singular = false;  // leg stretched / out of reach: no wrench
};

struct TouchdownEvent {
  double time_s = 0;
  LegSide side = LegSide::kLeft;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

class WalkingBodyPlant {
 public:
  using Vec4 = Eigen::Vector4d;

  // Both feet in stance at the given ground points (z is set to 0). Throws
  // std::invalid_argument for bad parameters or a pose the legs cannot reach.
  WalkingBodyPlant(const WalkingBodyParams& params, const WalkingBodyState& initial,
                   const std::array<Eigen::Vector3d, 2>& feet_m);
  ~WalkingBodyPlant();
  WalkingBodyPlant(const WalkingBodyPlant&) = delete;
  WalkingBodyPlant& operator=(const WalkingBodyPlant&) = delete;

  // Held over the next advance(). Non-finite input throws (state unchanged).
  void set_torques(const std::array<Vec4, 2>& tau_Nm);
  void set_push(const Eigen::Vector3d& force_N);
  // Releases a stance foot: its joints start from the stance angles and rates.
  void lift(LegSide side);
  // Integrates to time_s() + dt_s, stopping at touch-downs. Throws std::runtime_error if CVODE
  // fails.
  void advance(double dt_s);

  double time_s() const { return time_s_; }
  WalkingBodyState state() const;
  bool in_stance(LegSide side) const { return stance_[static_cast<std::size_t>(side)]; }
  // Joint angles and rates (stance: from IK and the trunk's motion; swing: the states).
  Vec4 q(LegSide side) const;
  Vec4 qd(LegSide side) const;
  Eigen::Vector3d foot_position_m(LegSide side) const;  // ankle, world
  FootContactReport contact_report(LegSide side) const;
  const std::vector<TouchdownEvent>& touchdowns() const { return touchdowns_; }
  const WalkingBodyParams& params() const { return params_; }

 private:
  struct Solver;
  struct Eval;
  void derivatives(const double* y, double* dy, Eval* eval) const;
  void roots(const double* y, double* g) const;
  void stance_leg(const double* y, LegSide side, Vec4& q, Vec4& qd) const;
  FootContactReport stance_wrench(const double* y, LegSide side, const Vec4& q) const;
  void handle_roots();

  WalkingBodyParams params_;
  BipedLegs<double> legs_;
  Eigen::Matrix3d inertia_;
  std::unique_ptr<Solver> solver_;
  std::array<Vec4, 2> tau_{Vec4::Zero(), Vec4::Zero()};
  Eigen::Vector3d push_N_ = Eigen::Vector3d::Zero();
  std::array<bool, 2> stance_{true, true};
  std::array<bool, 2> armed_{false, false};
  std::array<Eigen::Vector3d, 2> pinned_m_;
  std::vector<TouchdownEvent> touchdowns_;
  double time_s_ = 0;
  bool restart_ = true;
};

}  // namespace plantar::sim
