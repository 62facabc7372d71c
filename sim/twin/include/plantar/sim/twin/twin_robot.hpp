// The whole robot with its firmware in the loop (issue 24 item 2): the TwinPlant (MuJoCo) and
// eight motor drivers, each the real motor-driver firmware (MotorDriverApp: measurements,
// current loop at 20 kHz, joint loop at 2 kHz, state machine, faults; MotorDriverNode: the CAN
// node with E2E, feedback at 1 kHz) on a DriveBoard (drive_board.hpp: the SUNDIALS PMSM plant,
// or an ideal current loop).
//
// Coupling (sim/twin/README.md has the measured error): MuJoCo steps at the twin's timestep
// h (a whole number n of PWM periods, 0.5 ms = 10 periods by default). At the start of each
// step every drive's rotor is put on MuJoCo's joint state (angle, velocity) and turns with the
// acceleration of the previous step over the n periods (constant-acceleration extrapolation);
// the firmware and the electrical plant run the n periods (the node polled every 2nd period,
// 10 kHz, as sim/nodes does); the output torque N K_t i_q, averaged over the step by the
// trapezoid rule, is MuJoCo's joint torque for that step. So the electrical side sees the
// mechanical motion one step ahead of its correction, the mechanics the torque a step's mean.
//
// Angles on CAN and in the firmware are the DRIVE convention: the URDF's angle (zero at the
// straight stance; drive_from_host in joint_map.hpp). truth() stays in the host's convention.
// Node ids default to plantard.toml's (1-4 left, 7-10 right). Each drive talks through the
// hw::CanController it is given (a SimCanBus endpoint, a vcan socket), or, if none, through an
// endpoint of the robot's own SimCanBus (internal_bus(), add a host with attach()).
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/sim/sim_can_bus.hpp"
#include "plantar/motor_driver/can_node.hpp"
#include "plantar/motor_driver/config.hpp"
#include "plantar/sim/twin/twin_plant.hpp"

namespace plantar::sim::twin {

enum class DriveFidelity { kFirmwarePmsm, kIdealCurrent };

struct TwinRobotConfig {
  TwinConfig plant;
  DriveFidelity fidelity = DriveFidelity::kFirmwarePmsm;
  std::array<std::uint8_t, kJoints> node_ids{1, 2, 3, 4, 7, 8, 9, 10};
  // Starting point of every drive's parameters (the firmware defaults); the robot then sets
  // the node id and the position limits (the URDF's, drive convention) per joint.
  motor_driver::MotorDriverConfig drive;
  std::string joint_config_path;  // joint_m107.toml (the PMSM plant)
  std::uint32_t seed = 1;         // sensor noise of the PMSM boards
};

// The firmware defaults, the repository's config files.
TwinRobotConfig default_twin_robot_config();

class TwinRobot {
 public:
  // drive_can[i] == nullptr: joint i's drive is attached to internal_bus().
  explicit TwinRobot(const TwinRobotConfig& config,
                     const std::array<hw::CanController*, kJoints>& drive_can = {});
  ~TwinRobot();
  TwinRobot(const TwinRobot&) = delete;
  TwinRobot& operator=(const TwinRobot&) = delete;

  // The plant standing (TwinPlant::reset_standing), every drive rebooted (power-on: the
  // firmware boots in switch-on disabled, its encoders on the new angles), time 0.
  void reset_standing(double knee_bend_rad);

  void step();             // one MuJoCo step with the firmware in the loop (n PWM periods)
  void step_period_1ms();  // lock-step: 1 ms of robot time (whole MuJoCo steps)

  TwinPlant& plant() { return *plant_; }
  const TwinTruth& truth() const { return plant_->truth(); }
  double time_s() const { return plant_->time_s(); }
  motor_driver::MotorDriver& driver(int joint);
  motor_driver::MotorDriverNode& node(int joint);
  hw::sim::SimCanBus& internal_bus() { return bus_; }
  // Output torque each drive applied over the last step (host = drive sign), N m.
  const JointArray& drive_torque_Nm() const { return torque_Nm_; }
  int periods_per_step() const { return periods_per_step_; }

  // In-process use without CAN: every drive through its state machine to operation enabled
  // (after at least one step(): the firmware must have sampled its encoders),
  // and a joint reference (drive convention) straight into the firmware (CommandResult per
  // joint; the command timeout still applies: repeat within command_timeout_s).
  void enable_all();
  void command_all(const std::array<motor_driver::JointReference, kJoints>& reference);

 private:
  struct Drive;
  void build_drives();

  TwinRobotConfig config_;
  std::unique_ptr<TwinPlant> plant_;
  hw::sim::SimCanBus bus_;
  std::array<hw::CanController*, kJoints> can_{};
  std::array<std::unique_ptr<Drive>, kJoints> drives_;
  int periods_per_step_ = 0;
  long period_count_ = 0;
  JointArray torque_Nm_{};
  JointArray qdd_radps2_{};
};

}  // namespace plantar::sim::twin
