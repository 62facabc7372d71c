#include "plantar/sim/twin/twin_robot.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <sstream>

#include "plantar/hw/sim/sim_flash.hpp"
#include "plantar/motor_driver/app.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/sim/pmsm_joint_params.hpp"
#include "plantar/sim/twin/drive_board.hpp"

namespace plantar::sim::twin {
namespace {

namespace md = motor_driver;

constexpr std::size_t kParamBytes = std::size_t{16} * 1024;  // as sim/nodes' motor board

std::string at(double t_s, int joint) {
  std::ostringstream s;
  s.precision(9);
  s << "twin drive " << kJointNames[static_cast<std::size_t>(joint)] << " at t = " << t_s << " s: ";
  return s.str();
}

}  // namespace

TwinRobotConfig default_twin_robot_config() {
  TwinRobotConfig c;
  c.plant = load_twin_config(default_twin_config_path());
  c.drive = motor_driver::kDefaultConfig;
  c.joint_config_path = default_joint_config_path();
  return c;
}

struct TwinRobot::Drive {
  Drive(const TwinRobotConfig& rc, const PmsmJointParams& joint, int index, double q_drive_rad,
        double position_min_rad, double position_max_rad, hw::CanController& can)
      : config(make_config(rc, index, position_min_rad, position_max_rad)),
        board(make_board(rc, joint, config, index, q_drive_rad)),
        params(kParamBytes, kParamBytes),
        app(config, {board->pwm(), board->adc(), board->motor_encoder(), board->output_encoder()}),
        node(app.driver(), config, rc.drive, can, params, board->clock(),
             motor_driver::kFirmwareVersion) {
    node.boot();
  }
  static motor_driver::MotorDriverConfig make_config(const TwinRobotConfig& rc, int index,
                                                     double lo, double hi) {
    motor_driver::MotorDriverConfig c = rc.drive;
    c.can_node_id = rc.node_ids[static_cast<std::size_t>(index)];
    c.position_min_rad = static_cast<float>(lo);
    c.position_max_rad = static_cast<float>(hi);
    return c;
  }
  static std::unique_ptr<DriveBoard> make_board(const TwinRobotConfig& rc,
                                                const PmsmJointParams& joint,
                                                const motor_driver::MotorDriverConfig& config,
                                                int index, double q_drive_rad) {
    if (rc.fidelity == DriveFidelity::kIdealCurrent) {
      return std::make_unique<IdealCurrentBoard>(joint, config, q_drive_rad);
    }
    return std::make_unique<PmsmDriveBoard>(joint, q_drive_rad,
                                            rc.seed * 16u + static_cast<std::uint32_t>(index));
  }

  motor_driver::MotorDriverConfig config;
  std::unique_ptr<DriveBoard> board;
  hw::sim::SimFlashStorage params;
  motor_driver::MotorDriverApp app;
  motor_driver::MotorDriverNode node;
  double torque_prev_Nm = 0;
};

TwinRobot::TwinRobot(const TwinRobotConfig& config,
                     const std::array<hw::CanController*, kJoints>& drive_can)
    : config_(config), plant_(std::make_unique<TwinPlant>(config.plant)) {
  const PmsmJointParams joint = load_pmsm_joint_params(config_.joint_config_path);
  const double periods = plant_->timestep_s() * joint.inverter.pwm_frequency_Hz;
  periods_per_step_ = static_cast<int>(std::lround(periods));
  if (periods_per_step_ < 1 || std::abs(periods - periods_per_step_) > 1e-9 ||
      std::abs(std::round(1e-3 / plant_->timestep_s()) * plant_->timestep_s() - 1e-3) > 1e-12) {
    throw TwinError(config_.plant.model_path +
                    ": sim.timestep_s must be a whole number of PWM "
                    "periods and divide 1 ms");
  }
  if (std::abs(joint.gear_ratio - config_.drive.gear_ratio) > 1e-6 ||
      joint.motor.pole_pairs != config_.drive.pole_pairs) {
    throw TwinError(config_.joint_config_path +
                    ": gear ratio / pole pairs differ from the drive's");
  }
  for (std::size_t i = 0; i < kJoints; ++i) {
    can_[i] = drive_can[i] != nullptr ? drive_can[i] : &bus_.attach();
  }
  build_drives();
}

TwinRobot::~TwinRobot() = default;

void TwinRobot::build_drives() {
  const PmsmJointParams joint = load_pmsm_joint_params(config_.joint_config_path);
  const mjModel* m = plant_->model();
  for (std::size_t i = 0; i < kJoints; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, std::string(kJointNames[i]).c_str());
    const double q = drive_from_host(static_cast<int>(i), plant_->truth().q_rad[i]);
    drives_[i].reset();
    drives_[i] = std::make_unique<Drive>(config_, joint, static_cast<int>(i), q,
                                         m->jnt_range[mj_index(j, 2)],
                                         m->jnt_range[mj_index(j, 2, 1)], *can_[i]);
  }
  period_count_ = 0;
  torque_Nm_ = {};
  qdd_radps2_ = {};
}

void TwinRobot::reset_standing(double knee_bend_rad) {
  plant_->reset_standing(knee_bend_rad);
  build_drives();
}

motor_driver::MotorDriver& TwinRobot::driver(int joint) {
  return drives_.at(static_cast<std::size_t>(joint))->app.driver();
}
motor_driver::MotorDriverNode& TwinRobot::node(int joint) {
  return drives_.at(static_cast<std::size_t>(joint))->node;
}

void TwinRobot::step() {
  const TwinTruth& t = plant_->truth();
  const JointArray qd_before = t.qd_radps;
  for (std::size_t i = 0; i < kJoints; ++i) {
    drives_[i]->board->prescribe_output_motion(drive_from_host(static_cast<int>(i), t.q_rad[i]),
                                               t.qd_radps[i], qdd_radps2_[i]);
  }
  JointArray torque_sum{};
  for (int k = 0; k < periods_per_step_; ++k) {
    const bool poll = period_count_ % 2 == 1;
    for (std::size_t i = 0; i < kJoints; ++i) {
      Drive& d = *drives_[i];
      d.board->run_period(d.app.driver());
      if (poll) {
        d.node.poll();
      }
      const double tau = d.board->output_torque_Nm();
      if (!std::isfinite(tau)) {
        throw TwinError(at(plant_->time_s(), static_cast<int>(i)) + "non-finite motor torque");
      }
      torque_sum[i] += 0.5 * (d.torque_prev_Nm + tau);  // trapezoid over the period
      d.torque_prev_Nm = tau;
    }
    ++period_count_;
  }
  for (std::size_t i = 0; i < kJoints; ++i) {
    torque_Nm_[i] = torque_sum[i] / periods_per_step_;
  }
  plant_->set_joint_torques_Nm(torque_Nm_);
  plant_->step();
  for (std::size_t i = 0; i < kJoints; ++i) {
    qdd_radps2_[i] = (plant_->truth().qd_radps[i] - qd_before[i]) / plant_->timestep_s();
  }
}

void TwinRobot::step_period_1ms() {
  const long steps = std::lround(1e-3 / plant_->timestep_s());
  for (long s = 0; s < steps; ++s) {
    step();
  }
}

void TwinRobot::enable_all() {
  for (std::size_t i = 0; i < kJoints; ++i) {
    // Enabled before its first sample, the joint loop's reference would start at 0 rad.
    if (driver(static_cast<int>(i)).status().periods == 0) {
      throw TwinError(at(plant_->time_s(), static_cast<int>(i)) +
                      "enable before the drive's first PWM period (step() first)");
    }
    const motor_driver::ControlResult r =
        driver(static_cast<int>(i)).control(motor_driver::NodeControl::kEnable);
    if (r != motor_driver::ControlResult::kAccepted) {
      throw TwinError(at(plant_->time_s(), static_cast<int>(i)) + "enable refused (code " +
                      std::to_string(static_cast<int>(r)) + ")");
    }
  }
}

void TwinRobot::command_all(const std::array<motor_driver::JointReference, kJoints>& reference) {
  for (std::size_t i = 0; i < kJoints; ++i) {
    const motor_driver::CommandResult r = driver(static_cast<int>(i)).command(reference[i]);
    if (r != motor_driver::CommandResult::kAccepted && r != motor_driver::CommandResult::kClamped) {
      const md::DriverStatus st = driver(static_cast<int>(i)).status();
      throw TwinError(at(plant_->time_s(), static_cast<int>(i)) + "command refused (code " +
                      std::to_string(static_cast<int>(r)) + ", drive state " +
                      std::to_string(static_cast<int>(st.state)) + ", first fault " +
                      std::to_string(static_cast<int>(st.first_fault)) + ")");
    }
  }
}

}  // namespace plantar::sim::twin
