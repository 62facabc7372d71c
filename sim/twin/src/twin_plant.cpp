#include "plantar/sim/twin/twin_plant.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <sstream>

#include "plantar/sim/twin/mjcf_scene.hpp"

namespace plantar::sim::twin {
namespace {

// MuJoCo's default error handler exits the process; the twin's throws instead (MuJoCo is built
// with unwind tables on Debian amd64), so a caller sees a TwinError.
void throw_mujoco_error(const char* msg) {
  throw TwinError(std::string("MuJoCo: ") + msg);
}

// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the working
// directory; the twin keeps the text instead and step() turns the warnings it cannot accept
// into a TwinError carrying it.
thread_local std::string last_mujoco_warning;
void keep_mujoco_warning(const char* msg) {
  last_mujoco_warning = msg;
}

std::string at_time(double t_s) {
  std::ostringstream s;
  s.precision(9);
  s << "twin at t = " << t_s << " s: ";
  return s.str();
}

mjModel* load_scene(const TwinConfig& config) {
  const std::string xml = make_mjcf_scene(config);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "plantar_twin_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    throw TwinError(config.model_path + ": MuJoCo VFS: cannot hold the generated scene");
  }
  const int idx = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (m == nullptr) {
    throw TwinError(config.model_path + ": generated MJCF scene: " + error);
  }
  return m;
}

int id_of(const mjModel* m, int type, std::string_view name, const std::string& file) {
  const int id = mj_name2id(m, type, std::string(name).c_str());
  if (id < 0) {
    throw TwinError(file + ": '" + std::string(name) + "' missing from the compiled model");
  }
  return id;
}

}  // namespace

TwinPlant::TwinPlant(const TwinConfig& config) : config_(config), rng_(config.seed) {
  mju_user_error = &throw_mujoco_error;
  mju_user_warning = &keep_mujoco_warning;
  model_ = load_scene(config_);
  data_ = mj_makeData(model_);
  if (data_ == nullptr) {
    mj_deleteModel(model_);
    throw TwinError(config_.model_path + ": MuJoCo could not allocate mjData");
  }
  for (int i = 0; i < kJoints; ++i) {
    const int j =
        id_of(model_, mjOBJ_JOINT, kJointNames[static_cast<std::size_t>(i)], config_.model_path);
    qpos_adr_[static_cast<std::size_t>(i)] = model_->jnt_qposadr[j];
    dof_adr_[static_cast<std::size_t>(i)] = model_->jnt_dofadr[j];
  }
  trunk_body_ = id_of(model_, mjOBJ_BODY, kTrunkLink, config_.model_path);
  for (std::size_t f = 0; f < 2; ++f) {
    foot_body_[f] = id_of(model_, mjOBJ_BODY, kFootLinks[f], config_.model_path);
  }
  const double mass = total_mass_kg();
  if (std::abs(mass - config_.expected_mass_kg) > 1e-6 * config_.expected_mass_kg) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw TwinError(config_.model_path + ": total link mass " + std::to_string(mass) +
                    " kg differs from gait.toml [robot] mass_kg " +
                    std::to_string(config_.expected_mass_kg));
  }
  std::uniform_real_distribution<double> bias(-1.0, 1.0);
  const double bias_max_radps = config_.imu.gyro_bias_max_dps * M_PI / 180.0;
  for (int k = 0; k < 3; ++k) {
    gyro_bias_radps_(k) = bias_max_radps * bias(rng_);
  }
  reset_standing(0.3);
}

TwinPlant::~TwinPlant() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

double TwinPlant::time_s() const {
  return data_->time;
}
double TwinPlant::timestep_s() const {
  return model_->opt.timestep;
}
double TwinPlant::total_mass_kg() const {
  double m = 0;
  for (int b = 1; b < model_->nbody; ++b) {
    m += model_->body_mass[b];
  }
  return m;
}

void TwinPlant::reset_standing(double knee_bend_rad) {
  // Feet under the hips: l2 sin(t2) + l3 sin(t2 + t3) = 0, with l2 (hip pitch to knee) and l3
  // (knee to ankle) the model's offsets of the shank and foot bodies in their parents.
  const int shank = model_->body_parentid[foot_body_[0]];
  const double thigh_m = Eigen::Vector3d::Map(model_->body_pos + mj_index(shank, 3)).norm();
  const double shank_m = Eigen::Vector3d::Map(model_->body_pos + mj_index(foot_body_[0], 3)).norm();
  const double t3 = knee_bend_rad;
  const double t2 = std::atan2(-shank_m * std::sin(t3), thigh_m + shank_m * std::cos(t3));
  const JointArray q{-kHalfPi, t2, t3, -t2 - t3, -kHalfPi, t2, t3, -t2 - t3};
  set_joint_state(q, JointArray{},
                  BasePose{Eigen::Vector3d(0, 0, 0), Eigen::Quaterniond::Identity()});
  // Lowest contact point of the feet with the base at z = 0, then lift the base by it.
  double lowest_m = 1e9;
  for (int g = 0; g < model_->ngeom; ++g) {
    const int b = model_->geom_bodyid[g];
    if (b == foot_body_[0] || b == foot_body_[1]) {
      lowest_m = std::min(lowest_m,
                          data_->geom_xpos[mj_index(g, 3, 2)] - model_->geom_size[mj_index(g, 3)]);
    }
  }
  set_joint_state(q, JointArray{},
                  BasePose{Eigen::Vector3d(0, 0, -lowest_m), Eigen::Quaterniond::Identity()});
}

void TwinPlant::set_joint_state(const JointArray& q_rad, const JointArray& qd_radps,
                                const BasePose& base, const Eigen::Matrix<double, 6, 1>& base_vel) {
  for (int i = 0; i < kJoints; ++i) {
    if (!std::isfinite(q_rad[static_cast<std::size_t>(i)]) ||
        !std::isfinite(qd_radps[static_cast<std::size_t>(i)])) {
      throw TwinError(at_time(data_->time) + "set_joint_state: non-finite joint " +
                      std::string(kJointNames[static_cast<std::size_t>(i)]));
    }
  }
  if (!base.pos_world_m.allFinite() || !base.quat_world.coeffs().allFinite() ||
      !(base.quat_world.norm() > 0.5) || !base_vel.allFinite()) {
    throw TwinError(at_time(data_->time) + "set_joint_state: non-finite or zero base pose");
  }
  mj_resetData(model_, data_);
  const Eigen::Quaterniond qb = base.quat_world.normalized();
  for (int k = 0; k < 3; ++k) {
    data_->qpos[k] = base.pos_world_m(k);
    data_->qvel[k] = base_vel(k);
    data_->qvel[3 + k] = base_vel(3 + k);
  }
  data_->qpos[3] = qb.w();
  data_->qpos[4] = qb.x();
  data_->qpos[5] = qb.y();
  data_->qpos[6] = qb.z();
  for (std::size_t i = 0; i < kJoints; ++i) {
    data_->qpos[qpos_adr_[i]] = urdf_from_host(static_cast<int>(i), q_rad[i]);
    data_->qvel[dof_adr_[i]] = qd_radps[i];
  }
  tau_host_Nm_ = {};
  push_until_s_ = -1;
  last_accel_world_mps2_ = Eigen::Vector3d(0, 0, 0);
  last_imu_t_s_ = -1;
  mj_forward(model_, data_);
  refresh_truth();
}

void TwinPlant::set_joint_torques_Nm(const JointArray& tau_Nm) {
  for (std::size_t i = 0; i < kJoints; ++i) {
    if (!std::isfinite(tau_Nm[i])) {
      throw TwinError(at_time(data_->time) + "non-finite torque command for " +
                      std::string(kJointNames[i]));
    }
  }
  tau_host_Nm_ = tau_Nm;
}

void TwinPlant::apply_push_world_N(const Eigen::Vector3d& force_N, double duration_s) {
  if (!force_N.allFinite() || !std::isfinite(duration_s) || duration_s < 0) {
    throw TwinError(at_time(data_->time) + "push: non-finite force or negative duration");
  }
  push_N_ = force_N;
  push_until_s_ = data_->time + duration_s;
}

void TwinPlant::step() {
  for (std::size_t i = 0; i < kJoints; ++i) {
    data_->qfrc_applied[dof_adr_[i]] = tau_host_Nm_[i];  // sign +1 (joint_map.hpp)
  }
  // The push acts on whole steps that start before its end (a duration of k steps is exact).
  const bool pushing = data_->time < push_until_s_ - 0.5 * model_->opt.timestep;
  for (int k = 0; k < 3; ++k) {
    data_->xfrc_applied[6 * trunk_body_ + k] = pushing ? push_N_(k) : 0.0;
  }
  const Eigen::Vector3d v_before(data_->qvel[0], data_->qvel[1], data_->qvel[2]);
  for (int w :
       {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL}) {
    data_->warning[w].number = 0;
  }
  const double t0 = data_->time;
  mj_step(model_, data_);
  // MuJoCo resets the state silently on a bad qpos/qvel/qacc (and drops contacts when full):
  // the twin stops instead.
  const char* names[] = {"bad qpos (non-finite or > 1e10)", "bad qvel (non-finite or > 1e10)",
                         "bad qacc (non-finite or > 1e10)", "contact buffer full",
                         "constraint buffer full"};
  int k = 0;
  for (int w :
       {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL}) {
    if (data_->warning[w].number > 0) {
      throw TwinError(at_time(t0) + "MuJoCo warning: " + names[k] + " (index " +
                      std::to_string(data_->warning[w].lastinfo) + "): " + last_mujoco_warning);
    }
    ++k;
  }
  check_finite_state("after step");
  last_accel_world_mps2_ =
      (Eigen::Vector3d(data_->qvel[0], data_->qvel[1], data_->qvel[2]) - v_before) /
      model_->opt.timestep;
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);
  refresh_truth();
}

void TwinPlant::step_for(double dt_s) {
  const double n = std::round(dt_s / model_->opt.timestep);
  if (!(n >= 0) || std::abs(n * model_->opt.timestep - dt_s) > 1e-9 * std::max(1.0, dt_s)) {
    throw TwinError(at_time(data_->time) + "step_for(" + std::to_string(dt_s) +
                    " s) is not a whole number of timesteps");
  }
  for (long i = 0; i < static_cast<long>(n); ++i) {
    step();
  }
}

void TwinPlant::check_finite_state(const char* where) const {
  for (int i = 0; i < model_->nq; ++i) {
    if (!std::isfinite(data_->qpos[i])) {
      throw TwinError(at_time(data_->time) + "non-finite qpos[" + std::to_string(i) + "] " + where);
    }
  }
  for (int i = 0; i < model_->nv; ++i) {
    if (!std::isfinite(data_->qvel[i]) || !std::isfinite(data_->qacc[i])) {
      throw TwinError(at_time(data_->time) + "non-finite qvel/qacc[" + std::to_string(i) + "] " +
                      where);
    }
  }
}

void TwinPlant::refresh_truth() {
  TwinTruth& t = truth_;
  t.t_s = data_->time;
  t.base_pos_world_m = Eigen::Vector3d(data_->qpos[0], data_->qpos[1], data_->qpos[2]);
  t.base_quat_world =
      Eigen::Quaterniond(data_->qpos[3], data_->qpos[4], data_->qpos[5], data_->qpos[6]);
  t.base_vel_world_mps = Eigen::Vector3d(data_->qvel[0], data_->qvel[1], data_->qvel[2]);
  t.base_omega_body_radps = Eigen::Vector3d(data_->qvel[3], data_->qvel[4], data_->qvel[5]);
  const int root = trunk_body_;
  t.com_world_m = Eigen::Vector3d::Map(data_->subtree_com + mj_index(root, 3));
  std::array<double, std::size_t{3} * 32> jacp{};  // nv = 14 <= 32
  if (model_->nv > 32) {
    throw TwinError(config_.model_path + ": more than 32 dofs");
  }
  mj_jacSubtreeCom(model_, data_, jacp.data(), root);
  for (int r = 0; r < 3; ++r) {
    double v = 0;
    for (int c = 0; c < model_->nv; ++c) {
      v += jacp[mj_index(r, model_->nv, c)] * data_->qvel[c];
    }
    t.com_vel_world_mps(r) = v;
  }
  for (std::size_t i = 0; i < kJoints; ++i) {
    t.q_rad[i] = host_from_urdf(static_cast<int>(i), data_->qpos[qpos_adr_[i]]);
    t.qd_radps[i] = data_->qvel[dof_adr_[i]];
    t.tau_applied_Nm[i] = tau_host_Nm_[i];
  }
  compute_foot_truth();
}

void TwinPlant::compute_foot_truth() {
  std::array<double, 2> fz_sum{};
  std::array<Eigen::Vector3d, 2> cop_moment{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (std::size_t f = 0; f < 2; ++f) {
    FootTruth& ft = truth_.feet[f];
    ft.force_world_N.setZero();
    const int b = foot_body_[f];
    ft.ankle_world_m = Eigen::Vector3d::Map(data_->xpos + mj_index(b, 3));
  }
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    const int b1 = model_->geom_bodyid[c.geom1];
    const int b2 = model_->geom_bodyid[c.geom2];
    for (std::size_t f = 0; f < 2; ++f) {
      const bool foot_is_2 = b2 == foot_body_[f] && b1 == 0;
      const bool foot_is_1 = b1 == foot_body_[f] && b2 == 0;
      if (!foot_is_1 && !foot_is_2) {
        continue;
      }
      mjtNum local[6];
      mj_contactForce(model_, data_, i, local);
      // Contact frame rows: normal (geom1 -> geom2), tangents; local is the force on geom2.
      Eigen::Vector3d f_world = Eigen::Vector3d::Zero();
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) {
          f_world(k) += c.frame[3 * r + k] * local[r];
        }
      }
      if (foot_is_1) {
        f_world = -f_world;
      }
      truth_.feet[f].force_world_N += f_world;
      fz_sum[f] += f_world.z();
      cop_moment[f] += f_world.z() * Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
    }
  }
  for (std::size_t f = 0; f < 2; ++f) {
    FootTruth& ft = truth_.feet[f];
    ft.in_contact = fz_sum[f] > 0;
    ft.cop_world_m = ft.in_contact
                         ? Eigen::Vector3d(cop_moment[f] / fz_sum[f])
                         : Eigen::Vector3d(ft.ankle_world_m.x(), ft.ankle_world_m.y(), 0.0);
    if (!ft.force_world_N.allFinite() || !ft.cop_world_m.allFinite()) {
      throw TwinError(at_time(data_->time) + "non-finite contact force on " +
                      std::string(kFootLinks[f]));
    }
  }
}

ImuSample TwinPlant::trunk_imu() {
  const double dt = last_imu_t_s_ < 0 ? model_->opt.timestep
                                      : std::max(model_->opt.timestep, data_->time - last_imu_t_s_);
  const bool first_sample = last_imu_t_s_ < 0;
  last_imu_t_s_ = data_->time;
  // The accelerometer's mean over the sample period (an IMU's low-pass, DLPF), not the last
  // MuJoCo step's: a sample every other step would alias the contact's step-to-step ringing.
  const Eigen::Vector3d v_now = truth_.base_vel_world_mps;
  const Eigen::Vector3d mean_accel_world =
      first_sample ? last_accel_world_mps2_ : Eigen::Vector3d((v_now - last_imu_vel_world_mps_) / dt);
  last_imu_vel_world_mps_ = v_now;
  const double bandwidth_Hz = 0.5 / dt;  // white noise sampled at 1/dt (Nyquist band)
  const double gyro_sigma =
      config_.imu.gyro_noise_density_dps_per_rtHz * M_PI / 180.0 * std::sqrt(bandwidth_Hz);
  const double accel_sigma = config_.imu.accel_noise_density_ug_per_rtHz * 1e-6 *
                             config_.imu.gravity_mps2 * std::sqrt(bandwidth_Hz);
  ImuSample s;
  s.t_s = data_->time;
  const Eigen::Matrix3d r_wb = truth_.base_quat_world.toRotationMatrix();
  const Eigen::Vector3d specific =
      r_wb.transpose() * (mean_accel_world + Eigen::Vector3d(0, 0, config_.gravity_mps2));
  for (int k = 0; k < 3; ++k) {
    s.gyro_body_radps(k) =
        truth_.base_omega_body_radps(k) + gyro_bias_radps_(k) + gyro_sigma * normal_(rng_);
    s.accel_body_mps2(k) = specific(k) + accel_sigma * normal_(rng_);
  }
  if (!s.gyro_body_radps.allFinite() || !s.accel_body_mps2.allFinite()) {
    throw TwinError(at_time(data_->time) + "trunk IMU: non-finite sample");
  }
  return s;
}

}  // namespace plantar::sim::twin
