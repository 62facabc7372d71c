// A DDS client of plantard (what a planner, a monitor or `plantar-cli` is): node health,
// joint states (every sample kept, for recording), rejections; joint commands and node
// requests. Single-threaded: call pump() (or wait()) to take what arrived.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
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
  void request(const std::string& bus, int node_id, int command);
  // Reads (write false) or writes a node's parameter through plantard; waits up to `seconds`
  // for the answer. Empty: no answer from plantard.
  std::optional<ParamAnswer> param(const std::string& bus, int node_id, int index, int subindex,
                                   bool write, int value_type, std::uint32_t value_raw,
                                   double seconds);

  const std::map<std::pair<std::string, int>, NodeView>& nodes() const { return nodes_; }
  int operational() const;
  double position(const std::string& joint) const;  // latest, NaN if unknown
  const std::vector<std::string>& joint_names() const { return names_; }
  std::vector<JointStateSample>& joint_states() { return joint_states_; }
  std::vector<std::string>& rejections() { return rejections_; }
  std::uint64_t samples(const std::string& topic) const;

  std::function<void(const NodeView&)> on_health;

 private:
  void take_joint_states();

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
  std::vector<JointStateSample> joint_states_;
  std::vector<std::string> rejections_;
  std::map<std::string, std::uint64_t> counts_;
};

}  // namespace plantar::cli
