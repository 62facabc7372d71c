// plantard's configuration (TOML, e.g. config/plantard.toml): buses, nodes, rates, limits, the
// DDS configuration file. Loading is strict: an unknown key, a missing key, a value of the
// wrong type or out of range, a node on an undeclared bus: ConfigError naming the file, the
// table and the key, before anything is opened.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "plantar/common/kelvin_voigt.hpp"
#include "plantar/gait/config.hpp"
#include "plantar/mpc/impact_mpc.hpp"
#include "plantar/softfoot/model_config.hpp"
#include "plantar/sole/config.hpp"

namespace plantar::plantard {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BusConfig {
  std::string name;           // the daemon's name for it (topics, logs)
  std::string interface;      // SocketCAN interface on the robot
  std::string sim_interface;  // on the simulated robot (vcan); empty: same as interface
  bool fd = true;
};

enum class NodeKind { kMotorDriver, kImuBoard };

struct JointLimits {
  double position_min_rad = -2.5;
  double position_max_rad = 2.5;
  double velocity_max_rad_s = 1.5;
  double torque_max_Nm = 100.0;
};

struct NodeConfig {
  std::string bus;
  std::uint8_t id = 0;
  NodeKind kind = NodeKind::kMotorDriver;
  std::string joint;  // motor drivers: the joint's name (JointState, JointCommand)
  JointLimits limits;
  std::string foot;  // IMU boards: "left" or "right"
};

struct DaemonConfig {
  std::filesystem::path dds_config;  // Cyclone DDS XML (resolved against the config's directory)
  std::filesystem::path log_dir;     // candump logs of every frame
  std::uint64_t log_rotate_bytes = 64ull << 20;
  int tick_hz = 1000;                  // command transmission and scheduling
  int imu_publish_hz = 100;            // each IMU's Imu_ sample at most this often (stream: 500)
  int heartbeat_timeout_periods = 3;   // node lost after this many missing heartbeats
  bool enable_on_start = false;        // enable each motor driver at each start (enable_policy.hpp)
  double command_timeout_s = 0.05;     // a joint with no DDS command for this long holds
  double max_command_rate_hz = 1000;   // DDS commands accepted per joint per second
  double max_position_step_rad = 0.5;  // a command further than this from the last: rejected
};

// [softfoot]: the SoftFoot estimator for every IMU board (host/plantard foot_contact.hpp).
struct SoftFootSchedule {
  std::filesystem::path model;  // config/softfoot.toml (resolved against the config's directory)
  double rate_hz = 100;         // estimates (and DDS samples) per second and foot
  double settle_s = 0.5;        // every IMU valid this long before the calibration starts
  double calibration_s = 1.0;   // frames averaged for the mounting offsets (foot unloaded)
  std::optional<softfoot::SoftFootConfig> foot;  // the model, read by load_config
  // Where each foot's good calibration is kept (<foot>_foot_calibration.toml): a restart then
  // needs no unloaded foot. Empty: calibrations are not stored.
  std::filesystem::path calibration_dir{};
};

// [sole]: the sole deformation estimator for both feet (host/plantard foot_sole.hpp).
struct SoleSchedule {
  std::filesystem::path config;  // config/sole.toml (resolved against the config's directory)
  std::string material;          // one of its [materials]; empty: its [sole] material
  double rate_hz = 200;          // estimates per second and foot, at most
  std::optional<sole::SoleConfig> loaded;  // read by load_config
};

// [walking_mpc]: seed 003's SRB MPC on rt/plantar/body_state (host/plantard walking_mpc.hpp).
struct WalkingMpcSchedule {
  std::filesystem::path gait;  // config/gait.toml ([robot], [gait], [mpc]; resolved as above)
  double rate_hz = 50;         // plans per second, at most (one per new BodyState)
  int knots = 0;               // > 0: instead of the gait file's [mpc] knots (same horizon)
  std::optional<gait::GaitFile> loaded;  // read by load_config
};

// [impact_mpc]: seed 002's penetration MPC for each foot's touchdown on the soft ground (host/
// plantard impact_plan.hpp). The contact-space bounds are given here (a box), not derived from
// the leg's Jacobian and joint limits.
struct ImpactMpcSchedule {
  double rate_hz = 20;                  // plans per second and foot in swing, at most
  mpc::ImpactMpcConfig mpc;             // horizon, dt, desired force, weights
  KelvinVoigtParams<double> material;   // the ground along the normal, the leg's effective mass
  double max_penetration_m = 0.02;      // eq. 13: z_max
  double max_velocity_mps = 1.0;        // |z_dot| bound (eq. 10)
  double max_deceleration_mps2 = 10.0;  // |z_ddot| bound (eq. 12, box)
  double max_force_N = 400.0;           // 0 <= f <= this (eq. 12, box)
};

// [locomotion]: the walking stack (host/locomotion: floating-base KF + seed 003's SRB MPC or
// VMC) on the drives' joint states and the trunk IMU, commanding the drives in impedance mode
// (host/plantard locomotion_bridge.hpp).
struct LocomotionSchedule {
  std::filesystem::path gait;  // config/gait.toml ([robot], [gait], [mpc], [swing], [vmc])
  std::string mode = "mpc";    // "mpc" or "vmc" (the baseline, through the same path)
  int steps = 0;               // > 0: instead of the gait file's [gait] steps
  // The 8 joints in the walking stack's order (L hip roll, hip pitch, knee, ankle pitch, R same)
  // and each drive's zero in the stack's angles (leg4.hpp: q_stack = q_drive + offset).
  std::array<std::string, 8> joints{};
  std::array<double, 8> joint_offsets_rad{};
  std::string trunk_imu_bus;   // the bus and node id of the TrunkImu frames
  int trunk_imu_node = 40;
  double trunk_imu_timeout_s = 0.01;  // no sample for this long: the stack goes safe
  std::optional<std::array<double, 12>> mpc_state_weights;  // instead of [mpc] state_weights
  std::optional<gait::GaitFile> loaded;                      // read by load_config
};

struct PlantardConfig {
  DaemonConfig daemon;
  std::optional<LocomotionSchedule> locomotion;  // absent or enabled = false: no walking
  std::optional<SoftFootSchedule> softfoot;       // absent: IMU orientations only, no forces
  std::optional<SoleSchedule> sole;               // absent: no sole estimation
  std::optional<WalkingMpcSchedule> walking_mpc;  // absent or enabled = false: no walking plans
  std::optional<ImpactMpcSchedule> impact_mpc;    // absent or enabled = false: no impact plans
  std::vector<BusConfig> buses;
  std::vector<NodeConfig> nodes;

  const BusConfig* bus(const std::string& name) const;
};

// sim: every bus uses its sim_interface (the simulated robot on vcan). load_config also reads
// the files the configuration names ([softfoot] model, [sole] config, [walking_mpc] gait);
// parse_config reads nothing else.
PlantardConfig load_config(const std::filesystem::path& path, bool sim = false);
PlantardConfig parse_config(const std::string& text, const std::filesystem::path& origin,
                            bool sim = false);

}  // namespace plantar::plantard
