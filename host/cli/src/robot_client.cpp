#include "plantar/cli/robot_client.hpp"

#include <cmath>
#include <cstdio>
#include <thread>

namespace plantar::cli {

using dds::QosProfile;

RobotClient::RobotClient()
    : health_(dp_, &plantar_msg_NodeHealth_desc, "rt/plantar/health", QosProfile::kState),
      rejections_reader_(dp_, &plantar_msg_CommandRejection_desc, "rt/plantar/command_rejections",
                         QosProfile::kEvents),
      commands_(dp_, &plantar_msg_JointCommand_desc, "rt/plantar/joint_command",
                QosProfile::kCommand),
      requests_(dp_, &plantar_msg_NodeRequest_desc, "rt/plantar/node_request", QosProfile::kEvents),
      param_requests_(dp_, &plantar_msg_ParamRequest_desc, "rt/plantar/param_request",
                      QosProfile::kEvents),
      param_responses_(dp_, &plantar_msg_ParamResponse_desc, "rt/plantar/param_response",
                       QosProfile::kEvents) {
  dds_qos_t* q = dds::make_qos(QosProfile::kStream);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 20000);  // keep every sample between pumps
  states_ = dds_create_reader(dp_.id(),
                              dp_.topic(&sensor_msgs_msg_dds__JointState__desc,
                                        "rt/plantar/joint_states", QosProfile::kStream),
                              q, nullptr);
  dds_delete_qos(q);
  if (states_ < 0) throw dds::DdsError("reader rt/plantar/joint_states", states_);
}

RobotClient::~RobotClient() {
  dds_delete(states_);
}

void RobotClient::pump() {
  health_.take([&](const plantar_msg_NodeHealth& h, const dds_sample_info_t&) {
    NodeView& n = nodes_[{h.bus, h.node_id}];
    n = {h.bus,
         h.node_id,
         h.node_type,
         h.alive,
         h.node_state,
         h.drive_state,
         h.firmware_version,
         h.fault_code,
         h.alarm,
         static_cast<std::int64_t>(h.header.stamp.sec) * 1000000000 + h.header.stamp.nanosec};
    ++counts_["health"];
    if (on_health) on_health(n);
  });
  rejections_reader_.take([&](const plantar_msg_CommandRejection& r, const dds_sample_info_t&) {
    rejections_.push_back(std::string(r.joint) + ": " + r.reason);
    ++counts_["command_rejections"];
  });
  take_joint_states();
  take_feet();
  take_plans();
}

namespace {
std::int64_t stamp_ns(const builtin_interfaces_msg_dds__Time_& t) {
  return std::int64_t{t.sec} * 1000000000 + t.nanosec;
}
}  // namespace

void RobotClient::watch_foot(const std::string& foot) {
  if (contact_readers_.count(foot)) return;
  contact_readers_[foot] = std::make_unique<dds::Reader<plantar_msg_FootContact>>(
      dp_, &plantar_msg_FootContact_desc, "rt/plantar/" + foot + "_foot/contact",
      QosProfile::kStream);
}

void RobotClient::watch_imus(const std::string& foot, int count) {
  for (int k = 0; k < count; ++k) {
    char topic[64];
    std::snprintf(topic, sizeof topic, "rt/plantar/%s_foot/imu_%02d", foot.c_str(), k);
    auto& reader = imu_readers_[{foot, k}];
    if (!reader) {
      reader = std::make_unique<dds::Reader<sensor_msgs_msg_dds__Imu_>>(
          dp_, &sensor_msgs_msg_dds__Imu__desc, topic, QosProfile::kStream);
    }
  }
}

void RobotClient::take_feet() {
  for (auto& [foot, reader] : contact_readers_) {
    reader->take([&, foot = foot](const plantar_msg_FootContact& c, const dds_sample_info_t&) {
      FootContactView v;
      v.foot = foot;
      v.stamp_ns = stamp_ns(c.header.stamp);
      v.valid = c.valid;
      v.reason = c.reason;
      v.load_N = c.load_N;
      v.tendon_N = c.tendon_tension_N;
      v.cop_x_m = c.cop_x_m;
      v.age_s = c.age_s;
      v.contact_body = c.contact_body;
      for (std::uint32_t k = 0; k < c.body._length; ++k) v.body.emplace_back(c.body._buffer[k]);
      v.force_N.assign(c.normal_force_N._buffer,
                       c.normal_force_N._buffer + c.normal_force_N._length);
      if (foot_contacts_.size() >= 200000) foot_contacts_.pop_front();
      foot_contacts_.push_back(std::move(v));
      ++counts_["foot_contacts"];
    });
  }
  for (auto& [foot, reader] : sole_readers_) {
    reader->take([&, foot = foot](const plantar_msg_SoleDeformation& m, const dds_sample_info_t&) {
      soles_[foot] = {
          stamp_ns(m.header.stamp), m.valid,           m.reason,    m.ankle_reference_m.z,
          m.max_compression_m,      m.contact_area_m2, m.pitch_rad, m.roll_rad};
      ++counts_["sole"];
    });
  }
  for (auto& [key, reader] : imu_readers_) {
    reader->take([&, key = key](const sensor_msgs_msg_dds__Imu_& m, const dds_sample_info_t&) {
      imus_[key] = {stamp_ns(m.header.stamp), m.orientation.w, m.orientation.x, m.orientation.y,
                    m.orientation.z};
      ++counts_["imu"];
      if (on_imu) on_imu(key.first, key.second, imus_[key]);
    });
  }
}

void RobotClient::stance_reference(const std::string& foot, bool in_stance, const double force_N[3],
                                   double zmp_x_m, double zmp_y_m, double touchdown_x_m,
                                   double touchdown_y_m) {
  auto& w = stance_writers_[foot];
  if (!w) {
    w = std::make_unique<dds::Writer<plantar_msg_StanceReference>>(
        dp_, &plantar_msg_StanceReference_desc, "rt/plantar/" + foot + "_foot/stance_reference",
        QosProfile::kStream);
  }
  plantar_msg_StanceReference r{};
  const dds::Stamp s = dds::stamp_from_ns(dds::monotonic_ns());
  r.header.stamp = {s.sec, s.nanosec};
  r.header.frame_id = const_cast<char*>("world");
  r.in_stance = in_stance;
  r.force_N = {force_N[0], force_N[1], force_N[2]};
  r.zmp_x_m = zmp_x_m;
  r.zmp_y_m = zmp_y_m;
  r.touchdown_x_m = touchdown_x_m;
  r.touchdown_y_m = touchdown_y_m;
  w->write(r);
}

void RobotClient::body_state(const double com_m[3], const double quat_wxyz[4],
                             const double velocity_mps[3], const double angular_velocity_rad_s[3]) {
  if (!body_writer_) {
    body_writer_ = std::make_unique<dds::Writer<plantar_msg_BodyState>>(
        dp_, &plantar_msg_BodyState_desc, "rt/plantar/body_state", QosProfile::kStream);
  }
  plantar_msg_BodyState b{};
  const dds::Stamp s = dds::stamp_from_ns(dds::monotonic_ns());
  b.header.stamp = {s.sec, s.nanosec};
  b.header.frame_id = const_cast<char*>("stance");
  b.com_position_m = {com_m[0], com_m[1], com_m[2]};
  b.orientation = {quat_wxyz[1], quat_wxyz[2], quat_wxyz[3], quat_wxyz[0]};
  b.linear_velocity_mps = {velocity_mps[0], velocity_mps[1], velocity_mps[2]};
  b.angular_velocity_rad_s = {angular_velocity_rad_s[0], angular_velocity_rad_s[1],
                              angular_velocity_rad_s[2]};
  body_writer_->write(b);
}

void RobotClient::watch_plans() {
  if (!walking_reader_) {
    walking_reader_ = std::make_unique<dds::Reader<plantar_msg_WalkingPlan>>(
        dp_, &plantar_msg_WalkingPlan_desc, "rt/plantar/walking_plan", QosProfile::kStream);
  }
  for (const char* foot : {"left", "right"}) {
    auto& r = impact_readers_[foot];
    if (!r) {
      r = std::make_unique<dds::Reader<plantar_msg_ImpactPlan>>(
          dp_, &plantar_msg_ImpactPlan_desc,
          std::string("rt/plantar/") + foot + "_foot/impact_plan", QosProfile::kStream);
    }
  }
}

void RobotClient::take_plans() {
  if (walking_reader_) {
    walking_reader_->take([&](const plantar_msg_WalkingPlan& p, const dds_sample_info_t&) {
      WalkingPlanView& v = walking_plan_;
      v.stamp_ns = stamp_ns(p.header.stamp);
      v.status = p.status;
      v.fallback = p.fallback;
      v.left_stance = p.left_stance;
      v.right_stance = p.right_stance;
      v.left_force_z_N = p.left_force_N.z;
      v.right_force_z_N = p.right_force_N.z;
      v.solve_time_s = p.solve_time_s;
      ++v.count;
      ++counts_["walking_plans"];
    });
  }
  for (auto& [foot, reader] : impact_readers_) {
    reader->take([&, foot = foot](const plantar_msg_ImpactPlan& p, const dds_sample_info_t&) {
      ImpactPlanView& v = impact_plans_[foot];
      v.status = p.status;
      v.pre_impact_velocity_mps = p.pre_impact_velocity_mps;
      v.final_force_N = p.force_N._length > 0 ? p.force_N._buffer[p.force_N._length - 1] : 0.0;
      ++v.count;
      ++counts_["impact_plans"];
    });
  }
}

void RobotClient::watch_sole(const std::string& foot) {
  if (sole_readers_.count(foot)) return;
  sole_readers_[foot] = std::make_unique<dds::Reader<plantar_msg_SoleDeformation>>(
      dp_, &plantar_msg_SoleDeformation_desc, "rt/plantar/" + foot + "_foot/sole",
      QosProfile::kStream);
}

const FootContactView* RobotClient::latest_contact(const std::string& foot) const {
  for (auto it = foot_contacts_.rbegin(); it != foot_contacts_.rend(); ++it) {
    if (it->foot == foot) return &*it;
  }
  return nullptr;
}

void RobotClient::take_joint_states() {
  for (;;) {
    void* samples[256] = {nullptr};
    dds_sample_info_t infos[256];
    const dds_return_t n = dds_take(states_, samples, infos, 256, 256);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* s = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
      JointStateSample out{std::int64_t{s->header.stamp.sec} * 1000000000 + s->header.stamp.nanosec,
                           {s->position._buffer, s->position._buffer + s->position._length},
                           {s->velocity._buffer, s->velocity._buffer + s->velocity._length},
                           {s->effort._buffer, s->effort._buffer + s->effort._length}};
      if (names_.empty()) {
        for (std::uint32_t k = 0; k < s->name._length; ++k) names_.emplace_back(s->name._buffer[k]);
      }
      if (joint_states_.size() >= joint_state_history_) joint_states_.pop_front();
      joint_states_.push_back(std::move(out));
      ++counts_["joint_states"];
    }
    dds_return_loan(states_, samples, n);
  }
}

bool RobotClient::wait(const std::function<bool()>& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    pump();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pump();
  return done();
}

void RobotClient::command(const std::vector<std::string>& joints,
                          const std::vector<double>& position_rad) {
  std::vector<char*> names;
  for (const std::string& j : joints) names.push_back(const_cast<char*>(j.c_str()));
  std::vector<double> p = position_rad;
  plantar_msg_JointCommand c{};
  const dds::Stamp s = dds::stamp_from_ns(dds::monotonic_ns());
  c.header.stamp = {s.sec, s.nanosec};
  c.header.frame_id = const_cast<char*>("plantar-cli");
  c.name = {static_cast<std::uint32_t>(names.size()), static_cast<std::uint32_t>(names.size()),
            names.data(), false};
  c.position_rad = {static_cast<std::uint32_t>(p.size()), static_cast<std::uint32_t>(p.size()),
                    p.data(), false};
  commands_.write(c);
}

bool RobotClient::request(const std::string& bus, int node_id, int command, double seconds) {
  if (!wait([&] { return requests_.matched_readers() > 0; }, seconds)) return false;
  plantar_msg_NodeRequest r{};
  r.header.frame_id = const_cast<char*>("plantar-cli");
  r.bus = const_cast<char*>(bus.c_str());
  r.node_id = static_cast<std::uint8_t>(node_id);
  r.command = static_cast<std::uint8_t>(command);
  requests_.write(r);
  return requests_.wait_for_acks(seconds);
}

int RobotClient::operational() const {
  int n = 0;
  for (const auto& [key, node] : nodes_) n += node.operational() ? 1 : 0;
  return n;
}

double RobotClient::position(const std::string& joint) const {
  for (std::size_t k = 0; k < names_.size(); ++k) {
    if (names_[k] == joint && !joint_states_.empty() &&
        k < joint_states_.back().position_rad.size()) {
      return joint_states_.back().position_rad[k];
    }
  }
  return std::nan("");
}

std::optional<ParamAnswer> RobotClient::param(const std::string& bus, int node_id, int index,
                                              int subindex, bool write, int value_type,
                                              std::uint32_t value_raw, double seconds) {
  plantar_msg_ParamRequest r{};
  r.bus = const_cast<char*>(bus.c_str());
  r.node_id = static_cast<std::uint8_t>(node_id);
  r.index = static_cast<std::uint16_t>(index);
  r.subindex = static_cast<std::uint8_t>(subindex);
  r.write = write;
  r.value_type = static_cast<std::uint8_t>(value_type);
  r.value_raw = value_raw;
  r.request_id = next_param_id_++;
  param_requests_.write(r);
  std::optional<ParamAnswer> answer;
  wait(
      [&] {
        param_responses_.take([&](const plantar_msg_ParamResponse& m, const dds_sample_info_t&) {
          if (m.request_id == r.request_id) {
            answer = ParamAnswer{m.result, m.value_type, m.value_raw, m.reason};
          }
        });
        return answer.has_value();
      },
      seconds);
  return answer;
}

std::uint64_t RobotClient::samples(const std::string& topic) const {
  const auto it = counts_.find(topic);
  return it == counts_.end() ? 0 : it->second;
}

}  // namespace plantar::cli
