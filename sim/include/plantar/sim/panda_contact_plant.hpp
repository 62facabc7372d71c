// SUNDIALS (CVODE) model of the Panda arm pressing a soft object (seed 002's experiment):
// rigid-body dynamics M(q) q_ddot + h(q, q_dot) = tau + J^T F, with a unilateral Kelvin-Voigt
// contact between the tool point and the top face of a soft object lying on a rigid table.
//
// Contact (kelvin_voigt.hpp convention): n is the unit penetration direction (down, -z of the
// base), the object's top face is the plane n.x = n.surface_point; penetration
// z = n.(p_tool - surface_point), z_dot = n.v_tool. While z > 0 the material pushes back
// with f = max(0, alpha z + beta z_dot) along -n (F = -f n on the tool, no friction: the tool
// only moves along n in the experiment); for z <= 0 there is no contact. The object itself is
// massless (its 0.1 kg are small against the arm's ~3 kg effective mass): a Kelvin-Voigt
// element on a rigid table. ContactMismatch (issue 26) swaps in other laws (Hunt-Crossley, a
// stiffening foam), gives the object's face a mass behind a stiff skin, and delays the force
// sensor: the plant then disagrees with the model the controller's RLS fits.
//
// CVODE (BDF, dense Newton) with root finding on z (touch, release) and on alpha z + beta z_dot
// (the material stops pushing while still compressed): the right-hand side is only piecewise
// smooth (the damper force jumps at touch), so the integrator stops at every such event and
// restarts there. Torques are held over each advance() (zero-order hold, the 1 kHz controller);
// CVODE restarts when they change. An energy ledger is integrated with the state:
//   (T + V)(t) - (T + V)(0) = W_actuators - W_material,
// W_actuators = int tau . q_dot dt, W_material = int f z_dot dt (the work done on the object).
#pragma once

#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "plantar/sim/panda_params.hpp"

namespace plantar::sim {

// The material law f(z, z_dot) of the object (issue 26: laws other than the MPC's KV).
enum class ContactLaw {
  kKelvinVoigt,   // alpha z + beta z_dot
  kHuntCrossley,  // (z / z_r)^n (alpha z_r + beta z_dot): no force jump at touch; = KV at z_r
  kStiffening,    // alpha z (1 + (z / z_s)^2) + beta z_dot: a foam that densifies
};

// Effects beyond the massless Kelvin-Voigt object, all off by default. Ranges are checked by
// the plant's constructor, which names the field.
struct ContactMismatch {
  ContactLaw law = ContactLaw::kKelvinVoigt;
  double exponent = 1.5;                  // Hunt-Crossley n, 1..3
  double reference_penetration_m = 0.06;  // Hunt-Crossley z_r, 1e-3..0.5
  double stiffening_length_m = 0.08;      // stiffening z_s, 1e-3..1
  // The object's top face as a mass on the material (0 = massless, the old model). The tool
  // then touches the face through a stiff skin (spring-damper, unilateral); the material acts
  // between face and table (bonded: for a face above its rest height it pulls back linearly,
  // alpha u + beta u_dot). Gravity on the face is left out (its rest height is the preloaded one).
  double object_mass_kg = 0;                 // 0 or 1e-3..10
  double skin_stiffness_N_per_m = 1e5;       // 1e3..1e7
  double skin_damping_ratio = 0.3;           // 0..2, of sqrt(k_skin m)
  double force_sensor_delay_s = 0;           // sensed_force_N() lags by this, 0..0.05
};

struct SoftObjectParams {
  double stiffness_N_per_m = 0;                               // alpha
  double damping_Ns_per_m = 0;                                // beta
  Eigen::Vector3d surface_point_m = Eigen::Vector3d::Zero();  // a point of the top face
  Eigen::Vector3d normal = Eigen::Vector3d(0, 0, -1);         // penetration direction
  ContactMismatch mismatch;
};

struct PlantTolerances {
  double relative = 1e-8;
  double absolute_angle_rad = 1e-10;
  double absolute_speed_rad_s = 1e-8;
};

enum class ContactEventKind { kTouch, kRelease, kForceZero };

struct ContactEvent {
  double time_s = 0;
  ContactEventKind kind = ContactEventKind::kTouch;
};

struct ArmEnergy {
  double kinetic_J = 0;
  double potential_J = 0;
  double actuator_work_J = 0;  // int tau . q_dot dt
  double material_work_J = 0;  // int f z_dot dt
};

class PandaContactPlant {
 public:
  PandaContactPlant(const PandaParams& params, const SoftObjectParams& object,
                    const PandaVector& q0, const PandaVector& qd0,
                    const PlantTolerances& tolerances = PlantTolerances{});
  ~PandaContactPlant();
  PandaContactPlant(const PandaContactPlant&) = delete;
  PandaContactPlant& operator=(const PandaContactPlant&) = delete;

  // Joint torques held over the next advance(); non-finite torques throw (state unchanged).
  void set_torques(const PandaVector& tau_Nm);
  // Integrates to time_s() + dt_s, stopping at contact events on the way. Throws
  // std::runtime_error if CVODE fails.
  void advance(double dt_s);

  double time_s() const { return time_s_; }
  PandaVector q() const;
  PandaVector qd() const;
  // Joint accelerations at the current state and torques (from the dynamics).
  PandaVector qdd() const;
  double penetration_m() const;
  double penetration_rate_mps() const;
  double contact_force_N() const;  // f >= 0, along -n on the tool
  // What the wrist's force sensor reads now: contact_force_N() of force_sensor_delay_s ago (the
  // last advance() end at or before it; 0 before the start).
  double sensed_force_N() const;
  double object_face_displacement_m() const;  // u, 0 for a massless object
  ArmEnergy energy() const;
  const std::vector<ContactEvent>& events() const { return events_; }
  const PandaDynamics& model() const { return model_; }
  const PandaVector& torques() const { return tau_; }

 private:
  struct Solver;
  struct Contact {
    double z_m = 0;
    double z_dot_mps = 0;
    double force_N = 0;              // on the tool
    double unclipped_N = 0;          // the law's value before max(0, .) (force-zero root)
    double face_force_N = 0;         // material on the face (massive object only)
    Eigen::Matrix<double, 1, 7> j1;  // n^T J_v
  };
  Contact contact_at(const PandaVector& q, const PandaVector& qd, double u_m = 0,
                     double u_dot_mps = 0) const;
  Contact contact_at_state(const double* y) const;
  double material_force_N(double z_m, double z_dot_mps) const;  // the law, unclipped
  bool massive() const { return object_.mismatch.object_mass_kg > 0; }
  void derivatives(const double* y, double* dy) const;
  void roots(const double* y, double* g) const;
  void record_events(const int* flags);

  PandaParams params_;
  PandaDynamics model_;
  SoftObjectParams object_;
  std::unique_ptr<Solver> solver_;
  PandaVector tau_ = PandaVector::Zero();
  double time_s_ = 0;
  bool inputs_changed_ = true;
  std::vector<ContactEvent> events_;
  std::deque<std::pair<double, double>> force_history_;  // (time, contact force), for the sensor
};

}  // namespace plantar::sim
