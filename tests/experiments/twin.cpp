// Experiment twin (issue 24 item 3): the MuJoCo twin checked against physics. Energy is
// conserved with contact and damping off; a free fall and a pendulum follow their closed
// forms; a push changes the momentum by its impulse; standing joint torques are compared with
// the host's tau = -J^T w (twin_standing.cpp) and the feet carry the weight; the firmware-in-
// the-loop coupling is measured against a finer one (twin_coupling.cpp).
// Writes out/twin/{summary.json, *.csv, *.png}; exits 1 when a bar fails.
#include <mujoco/mujoco.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

#include "experiment_args.hpp"
#include "plantar/sim/twin/twin_plant.hpp"
#include "twin_checks.hpp"

namespace plantar::twin_experiment {
namespace tw = plantar::sim::twin;

namespace {

// A plant for the conservative checks: no damping, no Coulomb friction, no contact, no joint
// limits (both are dissipative constraints), RK4.
std::unique_ptr<tw::TwinPlant> conservative_plant(int integrator = mjINT_RK4) {
  tw::TwinConfig c = tw::load_twin_config(tw::default_twin_config_path());
  c.joint_damping = false;
  c.joint_coulomb = false;
  auto plant = std::make_unique<tw::TwinPlant>(c);
  mjModel* m = plant->mutable_model();
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT;
  m->opt.integrator = integrator;
  return plant;
}

// Flying in the air with random joint and base velocities (seeded).
void throw_in_the_air(tw::TwinPlant& plant, Eigen::Matrix<double, 6, 1>& base_vel) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  tw::JointArray q{}, qd{};
  for (std::size_t i = 0; i < tw::kJoints; ++i) {
    q[i] = tw::kHostOffset_rad[i] + 0.3 * u(rng);
    qd[i] = 2.0 * u(rng);
  }
  for (int k = 0; k < 6; ++k) {
    base_vel(k) = u(rng);
  }
  plant.set_joint_state(q, qd, {Eigen::Vector3d(0, 0, 3), Eigen::Quaterniond::Identity()},
                        base_vel);
}

}  // namespace

namespace {

// max |E(t) - E(0)| / KE(0) over 2 s of free flight; csv: the trace, or null.
double energy_drift(int integrator, std::ofstream* csv, double& kinetic0) {
  auto plant = conservative_plant(integrator);
  Eigen::Matrix<double, 6, 1> v;
  throw_in_the_air(*plant, v);
  double e0 = 0, worst = 0;
  const int steps = static_cast<int>(std::lround(2.0 / plant->timestep_s()));
  for (int k = 0; k < steps; ++k) {
    plant->step();
    const mjData* d = plant->data();
    const double e = d->energy[0] + d->energy[1];  // at the step's start state
    if (k == 0) {
      e0 = e;
      kinetic0 = d->energy[1];
    }
    worst = std::max(worst, std::abs(e - e0));
    if (csv != nullptr) {
      *csv << d->time - plant->timestep_s() << ',' << e - e0 << ',' << d->energy[1] << '\n';
    }
  }
  return worst / kinetic0;
}

}  // namespace

nlohmann::json check_energy(const fs::path& out) {
  std::ofstream csv(out / "energy.csv");
  csv << "t_s,energy_J,kinetic_J\n";
  double kinetic0 = 0;
  const double rk4 = energy_drift(mjINT_RK4, &csv, kinetic0);
  double unused = 0;
  const double euler = energy_drift(mjINT_EULER, nullptr, unused);
  nlohmann::json j = bar_entry(rk4, 1e-6, "1 (|E - E0| / KE0)", "energy.png",
                               "max |E(t) - E(0)| over 2 s of free flight with random joint and "
                               "base velocities, contact/damping/friction/limits off, RK4 0.5 ms");
  j["kinetic_energy_J"] = kinetic0;
  j["semi_implicit_euler_drift"] = euler;  // symplectic-like, O(h): reported, no bar
  return j;
}

nlohmann::json check_free_fall(const fs::path& out) {
  auto plant = conservative_plant();
  tw::TwinConfig c = plant->config();
  Eigen::Matrix<double, 6, 1> v;
  throw_in_the_air(*plant, v);
  const Eigen::Vector3d c0 = plant->truth().com_world_m;
  const Eigen::Vector3d v0 = plant->truth().com_vel_world_mps;
  const Eigen::Vector3d g(0, 0, -c.gravity_mps2);
  std::ofstream csv(out / "free_fall.csv");
  csv << "t_s,com_z_m,closed_form_z_m,error_m\n";
  double worst = 0;
  const int steps = static_cast<int>(std::lround(1.0 / plant->timestep_s()));
  for (int k = 0; k < steps; ++k) {
    plant->step();
    const double t = plant->time_s();
    const Eigen::Vector3d expected = c0 + v0 * t + 0.5 * g * t * t;
    const double err = (plant->truth().com_world_m - expected).norm();
    worst = std::max(worst, err);
    csv << t << ',' << plant->truth().com_world_m.z() << ',' << expected.z() << ',' << err << '\n';
  }
  return bar_entry(worst, 1e-6, "m", "free_fall.png",
                   "max |COM(t) - (c0 + v0 t + g t^2 / 2)| over 1 s, the legs flailing, RK4");
}

namespace {

// Compound pendulum of the straight left leg about its hip pitch axis, from the URDF's numbers
// (independently of MuJoCo): moment of inertia about the axis (parallel axes) plus the rotor's
// armature, mass and COM of the links below the axis.
struct PendulumModel {
  double inertia_kgm2 = 0, mass_kg = 0, com_x_m = 0, com_z_m = 0;
};

PendulumModel leg_pendulum(const tw::TwinConfig& c) {
  const auto model = urdf::parseURDFFile(c.model_path);
  PendulumModel p;
  double offset_z = 0;  // link origin below the axis (links parallel at the straight stance)
  for (const char* name : {"l_thigh", "l_shank", "l_foot"}) {
    const auto link = model->getLink(name);
    if (std::string(name) != "l_thigh") {
      offset_z += link->parent_joint->parent_to_joint_origin_transform.position.z;
    }
    const urdf::Inertial& in = *link->inertial;
    const double x = in.origin.position.x, z = offset_z + in.origin.position.z;
    p.inertia_kgm2 += in.iyy + in.mass * (x * x + z * z);
    p.mass_kg += in.mass;
    p.com_x_m += in.mass * x;
    p.com_z_m += in.mass * z;
  }
  p.com_x_m /= p.mass_kg;
  p.com_z_m /= p.mass_kg;
  p.inertia_kgm2 += c.armature_kgm2();
  return p;
}

}  // namespace

nlohmann::json check_pendulum(const fs::path& out) {
  auto plant = conservative_plant();
  const tw::TwinConfig& c = plant->config();
  mjModel* m = plant->mutable_model();
  // Everything but the left hip pitch locked by a huge inertia (1e10): the trunk and the other
  // joints then move by < 1e-7 over the run.
  const int pitch_dof = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "l_hip_pitch")];
  for (int dof = 0; dof < m->nv; ++dof) {
    if (dof != pitch_dof) {
      m->dof_armature[dof] = 1e10;
    }
  }
  const PendulumModel p = leg_pendulum(c);
  const double theta_eq = std::atan(p.com_x_m / -p.com_z_m);  // COM below the axis
  const double d = std::hypot(p.com_x_m, p.com_z_m);
  const double amplitude = 0.5;
  const double k = std::sin(amplitude / 2);
  const double period =
      4.0 * std::sqrt(p.inertia_kgm2 / (p.mass_kg * c.gravity_mps2 * d)) * std::comp_ellint_1(k);
  tw::JointArray q = tw::kHostOffset_rad;
  q[1] = theta_eq + amplitude;
  plant->set_joint_state(q, {}, {Eigen::Vector3d(0, 0, 3), Eigen::Quaterniond::Identity()});
  std::ofstream csv(out / "pendulum.csv");
  csv << "t_s,angle_rad\n";
  std::vector<double> maxima;  // times of the velocity's + to - crossings
  double qd_prev = 0, t_prev = 0;
  while (plant->time_s() < 6.0 * period) {
    plant->step();
    const double qd = plant->truth().qd_radps[1];
    const double t = plant->time_s();
    if (qd_prev > 0 && qd <= 0) {
      maxima.push_back(t_prev + (t - t_prev) * qd_prev / (qd_prev - qd));
    }
    qd_prev = qd;
    t_prev = t;
    csv << t << ',' << plant->truth().q_rad[1] << '\n';
  }
  const double measured = (maxima.back() - maxima.front()) / static_cast<double>(maxima.size() - 1);
  nlohmann::json j =
      bar_entry(std::abs(measured - period) / period, 1e-4, "1 (relative)", "pendulum.png",
                "period of the straight leg swinging 0.5 rad about its hip pitch "
                "axis vs 4 sqrt(I / (m g d)) K(sin(a / 2)) from the URDF's numbers");
  j["period_measured_s"] = measured;
  j["period_closed_form_s"] = period;
  j["inertia_kgm2"] = p.inertia_kgm2;
  return j;
}

namespace {

struct PushRun {
  Eigen::Vector3d impulse_Ns, momentum_change_Ns;
  double relative_error;
};

// F for 0.1 s on the trunk COM in free flight (no gravity, no contact; damping, Coulomb
// friction and limits on: internal forces), the legs flailing. csv: the trace, or null.
PushRun run_push(int integrator, std::ofstream* csv) {
  tw::TwinPlant plant(tw::load_twin_config(tw::default_twin_config_path()));
  mjModel* m = plant.mutable_model();
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_GRAVITY;
  m->opt.integrator = integrator;
  Eigen::Matrix<double, 6, 1> v;
  throw_in_the_air(plant, v);
  const double mass = plant.total_mass_kg();
  const Eigen::Vector3d p0 = mass * plant.truth().com_vel_world_mps;
  const Eigen::Vector3d force(30.0, 100.0, -20.0);
  const double duration = 0.1;
  plant.apply_push_world_N(force, duration);
  const int steps = static_cast<int>(std::lround(0.3 / plant.timestep_s()));
  for (int k = 0; k < steps; ++k) {
    plant.step();
    const Eigen::Vector3d dp = mass * plant.truth().com_vel_world_mps - p0;
    const double t = plant.time_s();
    if (csv != nullptr) {
      *csv << t << ',' << dp.x() << ',' << dp.y() << ',' << dp.z() << ','
           << force.y() * std::min(t, duration) << '\n';
    }
  }
  PushRun r;
  r.impulse_Ns = force * duration;
  r.momentum_change_Ns = mass * plant.truth().com_vel_world_mps - p0;
  r.relative_error = (r.momentum_change_Ns - r.impulse_Ns).norm() / r.impulse_Ns.norm();
  return r;
}

}  // namespace

nlohmann::json check_push_momentum(const fs::path& out) {
  std::ofstream csv(out / "push.csv");
  csv << "t_s,px_Ns,py_Ns,pz_Ns,impulse_y_Ns\n";
  const PushRun rk4 = run_push(mjINT_RK4, &csv);
  const PushRun implicit = run_push(mjINT_IMPLICIT, nullptr);
  nlohmann::json j = bar_entry(rk4.relative_error, 1e-6, "1 (relative)", "push.png",
                               "|delta p - F T| / |F T| of the whole robot's linear momentum, "
                               "F = (30, 100, -20) N for 0.1 s on the trunk COM, free flight, "
                               "RK4 0.5 ms");
  j["impulse_Ns"] = {rk4.impulse_Ns.x(), rk4.impulse_Ns.y(), rk4.impulse_Ns.z()};
  j["momentum_change_Ns"] = {rk4.momentum_change_Ns.x(), rk4.momentum_change_Ns.y(),
                             rk4.momentum_change_Ns.z()};
  j["implicit_integrator_relative_error"] = implicit.relative_error;  // the twin's default: O(h)
  return j;
}

}  // namespace plantar::twin_experiment

int main(int argc, char** argv) {
  namespace te = plantar::twin_experiment;
  const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
  try {
    te::fs::create_directories(args.out_dir);
    nlohmann::json summary;
    summary["machine_fidelity"] =
        "energy, free_fall, pendulum, push_momentum, standing_torques, contact_force_sum: "
        "torque-level TwinPlant (no drives); coupling: firmware in the loop (PMSM and ideal "
        "current)";
    summary["energy_conservation"] = te::check_energy(args.out_dir);
    summary["free_fall"] = te::check_free_fall(args.out_dir);
    summary["pendulum"] = te::check_pendulum(args.out_dir);
    summary["push_momentum"] = te::check_push_momentum(args.out_dir);
    nlohmann::json contact;
    summary["standing_torques"] = te::check_standing(args.out_dir, contact);
    summary["contact_force_sum"] = contact;
    summary["coupling"] = te::check_coupling(args.out_dir);
    bool pass = true;
    for (const auto& [name, entry] : summary.items()) {
      if (entry.is_object() && entry.contains("pass")) {
        pass = pass && entry["pass"].get<bool>();
        std::cout << (entry["pass"].get<bool>() ? "pass " : "FAIL ") << name << ": "
                  << entry["value"] << " (bar " << entry["bar"] << " " << entry["unit"] << ")\n";
      }
    }
    summary["pass"] = pass;
    std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
    plantar::test::plot(args, "plot_twin.py");
    return pass ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "twin experiment: " << e.what() << '\n';
    return 1;
  }
}
