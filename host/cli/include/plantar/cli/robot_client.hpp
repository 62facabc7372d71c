// A DDS client of plantard (what a planner, a monitor or `plantar-cli` is): node health,
// joint states (every sample kept, for recording), rejections; joint commands and node
// requests. Single-threaded: call pump() (or wait()) to take what arrived.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plantar/dds/dds.hpp"
#include "plantar_types.h"
#include "ros2_types.h"

namespace plantar::cli {

struct NodeView {
  std::string bus;
  int node_id = 0;
  int node_type = 0;
  bool alive = false;
  int node_state = 0;
  int drive_state = 255;
  std::string firmware_version;
  std::uint32_t fault_code = 0;
  std::string alarm;
  std::int64_t stamp_ns = 0;  // the daemon's time of the report (header stamp, realtime)
  bool operational() const { return alive && (node_type != 1 || drive_state == 4); }
};

// A node's answer to a parameter request (rt/plantar/param_response).
struct ParamAnswer {
  int result = 0;      // 0 ok .. 6 storage_error (can_defs Result); 254 no answer, 255 no such node
  int value_type = 0;  // 0 u32, 1 i32, 2 f32, 3 boolean
  std::uint32_t value_raw = 0;
  std::string reason;
};

struct JointStateSample {
  std::int64_t stamp_ns;
  std::vector<double> position_rad, velocity_rad_s, effort_Nm;
};

// One SoftFoot estimate (rt/plantar/<foot>_foot/contact).
struct FootContactView {
  std::string foot;
  std::int64_t stamp_ns = 0;  // the IMU frame's time (daemon clock, realtime)
  bool valid = false;
  std::string reason;
  double load_N = 0, tendon_N = 0, cop_x_m = 0, age_s = 0;
  int contact_body = -1;  // index into body
  std::vector<std::string> body;
  std::vector<double> force_N;
};

// One IMU's latest orientation (rt/plantar/<foot>_foot/imu_NN), w x y z.
struct ImuView {
  std::int64_t stamp_ns = 0;
  double w = 1, x = 0, y = 0, z = 0;
};

// One sole deformation estimate (rt/plantar/<foot>_foot/sole).
struct SoleView {
  std::int64_t stamp_ns = 0;
  bool valid = false;
  std::string reason;
  double ankle_z_m = 0, max_compression_m = 0, contact_area_m2 = 0, pitch_rad = 0, roll_rad = 0;
};

// The walking MPC's latest plan (rt/plantar/walking_plan) and a foot's latest touchdown plan
// (rt/plantar/<foot>_foot/impact_plan), with how many arrived.
struct WalkingPlanView {
  std::int64_t stamp_ns = 0;
  int status = -1;  // WalkingPlan.status: 0 optimal
  bool fallback = false, left_stance = false, right_stance = false;
  double left_force_z_N = 0, right_force_z_N = 0, solve_time_s = 0;
  std::uint64_t count = 0;
};
struct ImpactPlanView {
  int status = -1;  // ImpactPlan.status: 0 ok
  double pre_impact_velocity_mps = 0, final_force_N = 0;
  std::uint64_t count = 0;
};

class RobotClient {
 public:
  RobotClient();
  ~RobotClient();
  RobotClient(const RobotClient&) = delete;
  RobotClient& operator=(const RobotClient&) = delete;

  void pump();
  // Pumps until done() or the timeout; returns done().
  bool wait(const std::function<bool()>& done, double seconds);

  void command(const std::vector<std::string>& joints, const std::vector<double>& position_rad);
  // The joint_command writer (its 50 ms deadline: dds_get_offered_deadline_missed_status).
  dds_entity_t command_writer() const { return commands_.id(); }
  // command as can_defs NodeControl: 1 enable, 2 disable, 3 quick stop, 4 fault reset, 5 reboot.
  // Waits (pumping) up to `seconds` for a reader of the requests (plantard's) to match, writes,
  // and waits up to `seconds` more for every matched reader's acknowledgement: false if there
  // was no reader or one did not acknowledge (it died, or is not plantard's). What plantard
  // then does shows on the health topic.
  bool request(const std::string& bus, int node_id, int command, double seconds = 2.0);
  // The readers of the requests matched now (plantard's; a killed one's until its lease ends).
  int request_readers() const { return requests_.matched_readers(); }
  // Reads (write false) or writes a node's parameter through plantard; waits up to `seconds`
  // for the answer. Empty: no answer from plantard.
  std::optional<ParamAnswer> param(const std::string& bus, int node_id, int index, int subindex,
                                   bool write, int value_type, std::uint32_t value_raw,
                                   double seconds);

  const std::map<std::pair<std::string, int>, NodeView>& nodes() const { return nodes_; }
  int operational() const;
  double position(const std::string& joint) const;  // latest, NaN if unknown
  const std::vector<std::string>& joint_names() const { return names_; }
  // The joint states taken, oldest first: the newest joint_state_history() of them (default
  // kDefaultHistory, at least 1: position() reads the newest). A client that runs for hours
  // sets what it needs:
  // kept for ever they grow by ~50 kB/s at the robot's rate, and in User-Mode Linux the page
  // faults of a growing history stalled a soak's client for up to 0.85 s (docs/reliability.md).
  std::deque<JointStateSample>& joint_states() { return joint_states_; }
  static constexpr std::size_t kDefaultHistory = 200000;
  void set_joint_state_history(std::size_t samples) {
    joint_state_history_ = samples > 0 ? samples : 1;
  }
  std::size_t joint_state_history() const { return joint_state_history_; }
  std::vector<std::string>& rejections() { return rejections_; }
  std::uint64_t samples(const std::string& topic) const;

  // Subscribes to a foot's contact estimates ("left", "right"); the newest 200 000 are kept.
  void watch_foot(const std::string& foot);
  std::deque<FootContactView>& foot_contacts() { return foot_contacts_; }
  const FootContactView* latest_contact(const std::string& foot) const;
  // Subscribes to a foot's 13 IMU topics; latest orientation per IMU.
  void watch_imus(const std::string& foot, int count = 13);
  const std::map<std::pair<std::string, int>, ImuView>& imus() const { return imus_; }

  // A walking reference for a foot (rt/plantar/<foot>_foot/stance_reference): the ground's
  // force on the sole and the ZMP, world; in the air when !in_stance.
  void stance_reference(const std::string& foot, bool in_stance, const double force_N[3],
                        double zmp_x_m, double zmp_y_m, double touchdown_x_m, double touchdown_y_m);
  // The trunk's state for the walking MPC (rt/plantar/body_state, frame "stance"): COM [m],
  // orientation w x y z, COM velocity [m/s], angular velocity [rad/s].
  void body_state(const double com_m[3], const double quat_wxyz[4], const double velocity_mps[3],
                  const double angular_velocity_rad_s[3]);
  // Subscribes to the walking plans and both feet's impact plans; the latest of each is kept.
  void watch_plans();
  const WalkingPlanView& walking_plan() const { return walking_plan_; }
  const std::map<std::string, ImpactPlanView>& impact_plans() const { return impact_plans_; }
  // Subscribes to a foot's sole estimates; the latest is kept.
  void watch_sole(const std::string& foot);
  const std::map<std::string, SoleView>& soles() const { return soles_; }

  std::function<void(const NodeView&)> on_health;
  // Every IMU sample as it is taken (foot, IMU index, sample); imus() keeps the latest only.
  std::function<void(const std::string&, int, const ImuView&)> on_imu;

 private:
  void take_joint_states();
  void take_feet();
  void take_plans();

  dds::Participant dp_;
  dds::Reader<plantar_msg_NodeHealth> health_;
  dds::Reader<plantar_msg_CommandRejection> rejections_reader_;
  dds::Writer<plantar_msg_JointCommand> commands_;
  dds::Writer<plantar_msg_NodeRequest> requests_;
  dds::Writer<plantar_msg_ParamRequest> param_requests_;
  dds::Reader<plantar_msg_ParamResponse> param_responses_;
  std::uint32_t next_param_id_ = 1;
  dds_entity_t states_;
  std::map<std::pair<std::string, int>, NodeView> nodes_;
  std::vector<std::string> names_;
  std::deque<JointStateSample> joint_states_;
  std::size_t joint_state_history_ = kDefaultHistory;
  std::vector<std::string> rejections_;
  std::map<std::string, std::uint64_t> counts_;
  std::map<std::string, std::unique_ptr<dds::Reader<plantar_msg_FootContact>>> contact_readers_;
  std::deque<FootContactView> foot_contacts_;  // the newest 200 000
  std::map<std::pair<std::string, int>, std::unique_ptr<dds::Reader<sensor_msgs_msg_dds__Imu_>>>
      imu_readers_;
  std::map<std::pair<std::string, int>, ImuView> imus_;
  std::map<std::string, std::unique_ptr<dds::Writer<plantar_msg_StanceReference>>> stance_writers_;
  std::map<std::string, std::unique_ptr<dds::Reader<plantar_msg_SoleDeformation>>> sole_readers_;
  std::map<std::string, SoleView> soles_;
  std::unique_ptr<dds::Writer<plantar_msg_BodyState>> body_writer_;
  std::unique_ptr<dds::Reader<plantar_msg_WalkingPlan>> walking_reader_;
  std::map<std::string, std::unique_ptr<dds::Reader<plantar_msg_ImpactPlan>>> impact_readers_;
  WalkingPlanView walking_plan_;
  std::map<std::string, ImpactPlanView> impact_plans_;
};

}  // namespace plantar::cli
