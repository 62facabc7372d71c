#include "plantar/plantard/daemon.hpp"

#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include "plantar/can/candump_log.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/can/socketcan.hpp"
#include "plantar/common/rotations.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/plantard/command_gate.hpp"
#include "plantar/plantard/enable_policy.hpp"
#include "plantar/plantard/foot_contact.hpp"
#include "plantar/plantard/foot_sole.hpp"
#include "plantar/plantard/impact_plan.hpp"
#include "plantar/plantard/latency_histogram.hpp"
#include "plantar/plantard/locomotion_bridge.hpp"
#include "plantar/plantard/recorder.hpp"
#include "plantar/plantard/supervisor.hpp"
#include "plantar/plantard/systemd.hpp"
#include "plantar/plantard/walking_mpc.hpp"
#include "plantar_types.h"
#include "ros2_types.h"

namespace plantar::plantard {
namespace {

using JointState = sensor_msgs_msg_dds__JointState_;
using Imu = sensor_msgs_msg_dds__Imu_;
using Health = plantar_msg_NodeHealth;
using Rejected = plantar_msg_CommandRejection;
using Command = plantar_msg_JointCommand;
using Request = plantar_msg_NodeRequest;
using ParamIn = plantar_msg_ParamRequest;
using ParamOut = plantar_msg_ParamResponse;
using Contact = plantar_msg_FootContact;
using Wrench = geometry_msgs_msg_dds__WrenchStamped_;
using StanceIn = plantar_msg_StanceReference;
using SoleOut = plantar_msg_SoleDeformation;
using BodyIn = plantar_msg_BodyState;
using WalkingOut = plantar_msg_WalkingPlan;
using ImpactOut = plantar_msg_ImpactPlan;

constexpr std::array<const char*, 2> kFootNames = {"left", "right"};  // leg_index order

constexpr std::uint8_t kParamNoAnswer = 254;
constexpr std::uint8_t kParamNoSuchNode = 255;
constexpr std::int64_t kParamTimeoutNs = 500000000;  // a node answers within a few ms

const char* param_result_name(std::uint8_t result) {
  static constexpr const char* kNames[] = {
      "ok", "unknown index", "read only", "type mismatch", "out of range", "busy", "storage error"};
  if (result < std::size(kNames)) return kNames[result];
  return result == kParamNoAnswer ? "no answer from the node" : "no such node or not alive";
}

// A parameter request sent to a node and not answered yet; the CAN sequence (3 bits, per node)
// matches the answer.
struct PendingParam {
  std::string bus;
  std::uint8_t node_id;
  std::uint8_t sequence;
  std::uint16_t index;
  std::uint32_t request_id;
  std::int64_t deadline_ns;
};

void set_header(std_msgs_msg_dds__Header_& h, std::int64_t ns, const std::string& frame) {
  const dds::Stamp s = dds::stamp_from_ns(ns);
  h.stamp.sec = s.sec;
  h.stamp.nanosec = s.nanosec;
  h.frame_id = const_cast<char*>(frame.c_str());  // serialised by write(), never freed by us
}

// A DDS sequence over storage the caller keeps (a std::vector or an Eigen vector).
template <typename Sequence, typename Storage>
void view(Sequence& seq, Storage& storage) {
  seq._maximum = seq._length = static_cast<std::uint32_t>(storage.size());
  seq._buffer = storage.data();
  seq._release = false;
}

// The steady clock with realtime derived from it (CAN frame timestamps are realtime): one
// clock_gettime per read instead of two; the offset is re-measured every second.
class RealtimeClock {
 public:
  using Steady = std::chrono::steady_clock;
  RealtimeClock() { resync(Steady::now()); }
  Steady::time_point steady() const { return last_; }
  Steady::time_point read() {
    last_ = Steady::now();
    if (last_ >= next_resync_) resync(last_);
    return last_;
  }
  std::int64_t realtime_ns(Steady::time_point t) const {
    return offset_ns_ +
           std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  }

 private:
  void resync(Steady::time_point now) {
    offset_ns_ =
        realtime_ns_now() -
        std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
    last_ = now;
    next_resync_ = now + std::chrono::seconds(1);
  }
  static std::int64_t realtime_ns_now() {
    timespec t{};
    clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
  }
  std::int64_t offset_ns_ = 0;
  Steady::time_point last_{};
  Steady::time_point next_resync_{};
};

struct PendingJointStates {
  bool ready = false;
  std::int64_t stamp_ns = 0;  // the kernel timestamp of the frame that completed the cycle
  std::vector<double> position_rad, velocity_rad_s, effort_Nm;
};

// The SoftFoot pads in softfoot::SoftFootForces::contact_N order, as FootContact names them.
constexpr std::array<const char*, softfoot::kPadCount> kPadNames = {
    "heel",      "phalanx_1", "phalanx_2",  "phalanx_3", "phalanx_4",
    "phalanx_5", "phalanx_6", "metacarpus", "toe_tip"};

// The sole estimator of one foot and its topic (its input: Impl::stance_references).
struct Sole {
  std::string frame;  // "<foot>_foot"
  std::unique_ptr<SoleTracker> tracker;
  std::unique_ptr<dds::Writer<SoleOut>> estimates;
};

// The impact-aware MPC of one foot and its topic.
struct Impact {
  std::string frame;  // "<foot>_foot"
  std::unique_ptr<ImpactMpcTracker> tracker;
  std::unique_ptr<dds::Writer<ImpactOut>> plans;
};

geometry_msgs_msg_dds__Vector3_ vector3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// What the daemon runs and publishes for one IMU board with [softfoot] configured.
struct Foot {
  std::string frame;  // "<foot>_foot"
  std::unique_ptr<FootContactTracker> tracker;
  std::unique_ptr<dds::Writer<Contact>> contact;
  std::array<std::unique_ptr<dds::Writer<Wrench>>, softfoot::kPadCount> wrenches;
  std::array<std::string, softfoot::kPadCount> pad_frames;
};

}  // namespace

struct Daemon::Impl {
  Impl(const PlantardConfig& c, const DaemonOptions& o, Logger& l)
      : cfg(c),
        opt(o),
        log(l),
        supervisor(c),
        gate(c),
        joint_states(dp, &sensor_msgs_msg_dds__JointState__desc, "rt/plantar/joint_states",
                     dds::QosProfile::kStream),
        health(dp, &plantar_msg_NodeHealth_desc, "rt/plantar/health", dds::QosProfile::kState),
        rejections(dp, &plantar_msg_CommandRejection_desc, "rt/plantar/command_rejections",
                   dds::QosProfile::kEvents),
        commands(dp, &plantar_msg_JointCommand_desc, "rt/plantar/joint_command",
                 dds::QosProfile::kCommand),
        requests(dp, &plantar_msg_NodeRequest_desc, "rt/plantar/node_request",
                 dds::QosProfile::kEvents),
        param_requests(dp, &plantar_msg_ParamRequest_desc, "rt/plantar/param_request",
                       dds::QosProfile::kEvents),
        param_responses(dp, &plantar_msg_ParamResponse_desc, "rt/plantar/param_response",
                        dds::QosProfile::kEvents) {
    for (const NodeConfig& n : cfg.nodes) {
      if (n.kind == NodeKind::kMotorDriver) joint_names.push_back(n.joint);
      if (n.kind == NodeKind::kImuBoard) {
        for (int k = 0; k < kImusPerBoard; ++k) {
          char topic[64];
          std::snprintf(topic, sizeof topic, "rt/plantar/%s_foot/imu_%02d", n.foot.c_str(), k);
          imu_frames[{n.foot, k}] = n.foot + "_foot_imu_" + std::to_string(k);
          imu_writers[{n.foot, k}] = std::make_unique<dds::Writer<Imu>>(
              dp, &sensor_msgs_msg_dds__Imu__desc, topic, dds::QosProfile::kStream);
        }
        if (cfg.softfoot) add_foot(n);
      }
    }
    if (cfg.sole || cfg.walking_mpc || cfg.impact_mpc) add_stance_references();
    if (cfg.sole) add_soles();
    if (cfg.walking_mpc) add_walking_mpc();
    if (cfg.impact_mpc) add_impact_mpcs();
    if (cfg.locomotion) {
      locomotion = std::make_unique<LocomotionBridge>(*cfg.locomotion, cfg.nodes,
                                                      1.0 / cfg.daemon.tick_hz);
      if (opt.locomotion_log) {
        locomotion_log.emplace(*opt.locomotion_log);
        if (!*locomotion_log) throw std::runtime_error(opt.locomotion_log->string() + ": cannot open");
        *locomotion_log << "t_s,plan_t_s,phase,x_est_m,y_est_m,z_est_m,vx_est_mps,vy_est_mps,vz_est_mps,"
                           "roll_est_rad,pitch_est_rad,contact_left,contact_right,com_ref_x_m,com_ref_y_m,"
                           "zmp_ref_x_m,zmp_ref_y_m,mpc_status\n";
      }
    }
    cycle_seen.resize(cfg.buses.size());
    if (opt.record && !opt.replay_log) {
      recorder.emplace(cfg.daemon.log_dir, cfg.daemon.log_rotate_bytes);
    }
  }

  // ---- inputs -----------------------------------------------------------------------------
  void on_frame(std::size_t bus, const can::TimedFrame& tf, std::int64_t now_ns) {
    ++summary.frames_rx;
    if (opt.lockstep && tf.frame.id == can::SimClock::kInfo.base_id) {
      on_sim_clock(bus, tf);
      return;
    }
    record_received(bus, tf);
    if (tf.is_error_frame() || tf.is_extended() || tf.is_remote()) return;
    const can::Frame& f = tf.frame;
    if (locomotion && locomotion->is_trunk_imu(cfg.buses[bus].name, f)) {
      locomotion->on_trunk_imu(f, now_ns);
      return;
    }
    NodeStatus* node = supervisor.on_frame(bus, f, now_ns);
    if (node == nullptr || !node->frame_used) return;  // unknown node, or refused (E2E)
    const std::uint32_t base = f.id & ~can::kNodeIdMask;
    if (base == can::MotorFeedback::kInfo.base_id) {
      gate.hold(node->config->joint, node->position_rad);
      on_feedback(bus, *node, tf.timestamp_ns);
    } else if (base == can::ParamResponse::kInfo.base_id) {
      on_param_response(*node, f, now_ns);
    } else if (node->config->kind == NodeKind::kImuBoard) {
      on_imu_frame(*node, f, tf.timestamp_ns);
    }
  }

  // Lock-step: a bus's SimClock follows every frame of its period on that bus; the period is
  // complete once every bus has said so (lockstep_due). A repeated SimClock (the simulator's
  // start handshake retries) is not the bus's traffic and is not recorded.
  void on_sim_clock(std::size_t bus, const can::TimedFrame& tf) {
    can::SimClock c{};
    if (!can::decode(tf.frame, c).ok()) return;
    const auto t_us = static_cast<std::int64_t>(c.sim_time_us);
    if (t_us <= bus_clock_us[bus] && bus_clock_us[bus] >= 0) return;
    bus_clock_us[bus] = t_us;
    record_received(bus, tf);
  }

  // In lock-step the period's received frames are logged at its tick, bus by bus (the order in
  // which the kernel hands over the sockets is not the simulation's): the same run, the same log.
  void record_received(std::size_t bus, const can::TimedFrame& tf) {
    if (!recorder) return;
    if (opt.lockstep) {
      pending_rx[bus].push_back(tf);
    } else {
      recorder->record(tf, cfg.buses[bus].interface);
    }
  }

  void record_pending_rx() {
    for (std::size_t b = 0; b < pending_rx.size(); ++b) {
      for (const can::TimedFrame& tf : pending_rx[b]) recorder->record(tf, cfg.buses[b].interface);
      pending_rx[b].clear();
    }
  }

  void on_feedback(std::size_t bus, const NodeStatus& node, std::int64_t frame_ns) {
    cycle_seen[bus].insert(node.config->id);
    for (const NodeStatus& s : supervisor.nodes()) {
      if (s.config->bus == cfg.buses[bus].name && s.config->kind == NodeKind::kMotorDriver &&
          s.alive && !cycle_seen[bus].count(s.config->id)) {
        return;  // the bus's cycle is not complete yet
      }
    }
    cycle_seen[bus].clear();
    snapshot_joint_states(frame_ns);
    // Replayed frames come one at a time: every completed cycle is published, so a live run's
    // samples (a subset: see below) are all found again in its replay.
    if (opt.replay_log) publish_joint_states(0);
  }

  // A completed cycle's joint states, kept until the frames received together with it are
  // handled: a burst of frames (one read of the sockets) is published as one sample, the
  // latest complete cycle, stamped with the frame that completed it. One DDS write per burst,
  // not per cycle, is what keeps the daemon within a User-Mode Linux CPU.
  void snapshot_joint_states(std::int64_t frame_ns) {
    pending_states.stamp_ns = frame_ns;
    pending_states.position_rad.clear();
    pending_states.velocity_rad_s.clear();
    pending_states.effort_Nm.clear();
    for (const std::string& j : joint_names) {
      const NodeStatus* s = supervisor.find_joint(j);
      pending_states.position_rad.push_back(s->has_feedback ? s->position_rad : std::nan(""));
      pending_states.velocity_rad_s.push_back(s->has_feedback ? s->velocity_rad_s : std::nan(""));
      pending_states.effort_Nm.push_back(s->has_feedback ? s->torque_Nm : std::nan(""));
    }
    pending_states.ready = true;
  }

  // Writes the pending joint states, if any; `now_ns` (realtime) is when, for the latency.
  void publish_joint_states(std::int64_t now_ns) {
    if (!pending_states.ready) return;
    std::vector<char*> names;
    for (const std::string& j : joint_names) names.push_back(const_cast<char*>(j.c_str()));
    JointState m{};
    static const std::string frame = "plantar";
    set_header(m.header, pending_states.stamp_ns, frame);
    view(m.name, names);
    view(m.position, pending_states.position_rad);
    view(m.velocity, pending_states.velocity_rad_s);
    view(m.effort, pending_states.effort_Nm);
    joint_states.write(m, now_ns > 0 ? now_ns : pending_states.stamp_ns);
    ++summary.joint_states;
    note_latency(pending_states.stamp_ns, now_ns);
    pending_states.ready = false;
  }

  void on_imu_frame(const NodeStatus& node, const can::Frame& f, std::int64_t frame_ns) {
    const std::uint32_t base = f.id & ~can::kNodeIdMask;
    if (base == can::ImuQuatA::kInfo.base_id) on_quaternions<can::ImuQuatA>(node, f, frame_ns, 0);
    if (base == can::ImuQuatB::kInfo.base_id) on_quaternions<can::ImuQuatB>(node, f, frame_ns, 5);
    if (base == can::ImuQuatC::kInfo.base_id) on_quaternions<can::ImuQuatC>(node, f, frame_ns, 10);
  }

  // One ImuQuatA/B/C: each IMU's orientation on its Imu_ topic, and the set to the foot's
  // estimator. Signals: crc, alive counter, then per IMU w x y z status.
  template <typename Message>
  void on_quaternions(const NodeStatus& node, const can::Frame& f, std::int64_t frame_ns,
                      int first_imu) {
    Message m{};
    if (!can::decode(f, m).ok()) return;
    for (std::size_t j = 0; 2 + 5 * j + 4 < Message::kSignals.size(); ++j) {
      std::array<double, 5> q{};
      for (std::size_t i = 0; i < 5; ++i) q[i] = can::get_signal(m, 2 + 5 * j + i);
      if (static_cast<int>(q[4]) != static_cast<int>(can::ImuStatus::kOk)) continue;
      publish_imu(node.config->foot, first_imu + static_cast<int>(j), q.data(), frame_ns);
    }
    const auto foot = feet.find({node.config->bus, node.config->id});
    if (foot == feet.end()) return;
    if (auto estimate = foot->second.tracker->on_message(m, 1e-9 * static_cast<double>(frame_ns))) {
      publish_foot(foot->second, *estimate, frame_ns);
    }
  }

  // Both feet share one condensed sole (the same mesh and material).
  void add_soles() {
    const sole::SoleConfig& sc = *cfg.sole->loaded;
    const auto condensed =
        std::make_shared<const sole::CondensedSole>(sole::condense(sc, cfg.sole->material));
    for (const char* foot : kFootNames) {
      Sole& s = soles.emplace_back();
      s.frame = std::string(foot) + "_foot";
      s.tracker = std::make_unique<SoleTracker>(
          condensed, sc.material(cfg.sole->material).friction_coefficient, sc.ankle_in_sole_m,
          sc.pose, sc.contact, cfg.sole->rate_hz);
      s.estimates = std::make_unique<dds::Writer<SoleOut>>(dp, &plantar_msg_SoleDeformation_desc,
                                                           "rt/plantar/" + s.frame + "/sole",
                                                           dds::QosProfile::kStream);
    }
    log.info("sole", {{"material", cfg.sole->material},
                      {"contact_nodes", std::to_string(condensed->contact_count())}});
  }

  // One reader per foot for the walking stack's stance references: the sole estimator steps
  // them, the MPCs take the stance/swing phase from them.
  void add_stance_references() {
    for (std::size_t k = 0; k < kFootNames.size(); ++k) {
      stance_references[k] = std::make_unique<dds::Reader<StanceIn>>(
          dp, &plantar_msg_StanceReference_desc,
          "rt/plantar/" + std::string(kFootNames[k]) + "_foot/stance_reference",
          dds::QosProfile::kStream);
    }
  }

  // Every stance reference waiting, to the estimators and planners of its foot.
  void take_stance_references() {
    for (std::size_t k = 0; k < stance_references.size(); ++k) {
      if (!stance_references[k]) continue;
      stance_references[k]->take([&](const StanceIn& r, const dds_sample_info_t&) {
        if (!soles.empty()) soles[k].tracker->set_reference(stance_input(r));
        if (walking) walking->set_stance(k == 0 ? LegSide::kLeft : LegSide::kRight, r.in_stance);
        if (!impacts.empty()) impacts[k].tracker->set_swing(!r.in_stance);
      });
    }
  }

  static StanceInput stance_input(const StanceIn& r) {
    StanceInput in;
    in.in_stance = r.in_stance;
    in.target.force_N = {r.force_N.x, r.force_N.y, r.force_N.z};
    in.target.zmp_m = {r.zmp_x_m, r.zmp_y_m};
    in.touchdown_origin_m = {r.touchdown_x_m, r.touchdown_y_m};
    in.touchdown_yaw_rad = r.touchdown_yaw_rad;
    in.time_s = r.header.stamp.sec + 1e-9 * r.header.stamp.nanosec;
    return in;
  }

  // The newest stance reference of each foot, stepped when due; estimates published.
  void run_soles(std::int64_t now_ns) {
    for (Sole& s : soles) {
      if (auto out = s.tracker->step(1e-9 * static_cast<double>(now_ns)))
        publish_sole(s, *out, now_ns);
    }
  }

  void add_walking_mpc() {
    walking =
        std::make_unique<WalkingMpcTracker>(*cfg.walking_mpc->loaded, cfg.walking_mpc->rate_hz);
    body_states = std::make_unique<dds::Reader<BodyIn>>(
        dp, &plantar_msg_BodyState_desc, "rt/plantar/body_state", dds::QosProfile::kStream);
    walking_plans = std::make_unique<dds::Writer<WalkingOut>>(
        dp, &plantar_msg_WalkingPlan_desc, "rt/plantar/walking_plan", dds::QosProfile::kStream);
    log.info("walking_mpc", {{"rate_hz", std::to_string(cfg.walking_mpc->rate_hz)},
                             {"knots", std::to_string(cfg.walking_mpc->loaded->mpc.knots)}});
  }

  // The newest BodyState planned for when due; the plan published with the state's stamp.
  void run_walking_mpc(std::int64_t now_ns) {
    if (!walking) return;
    body_states->take([&](const BodyIn& b, const dds_sample_info_t&) {
      BodyInput in;
      in.com_m = {b.com_position_m.x, b.com_position_m.y, b.com_position_m.z};
      in.orientation =
          Eigen::Quaterniond(b.orientation.w, b.orientation.x, b.orientation.y, b.orientation.z);
      in.velocity_mps = {b.linear_velocity_mps.x, b.linear_velocity_mps.y, b.linear_velocity_mps.z};
      in.omega_rad_s = {b.angular_velocity_rad_s.x, b.angular_velocity_rad_s.y,
                        b.angular_velocity_rad_s.z};
      in.time_s = b.header.stamp.sec + 1e-9 * b.header.stamp.nanosec;
      // The plan answers the newest state: its stamp and frame, as received.
      body_stamp_ns = std::int64_t{b.header.stamp.sec} * 1000000000 + b.header.stamp.nanosec;
      body_frame = b.header.frame_id != nullptr ? b.header.frame_id : "";
      walking->set_body(in);
    });
    if (auto out = walking->step(1e-9 * static_cast<double>(now_ns))) {
      publish_walking_plan(*out, now_ns);
    }
  }

  void publish_walking_plan(const WalkingPlanOutput& out, std::int64_t now_ns) {
    std::vector<geometry_msgs_msg_dds__Vector3_> trajectory;
    for (const Eigen::Vector3d& c : out.com_trajectory_m) trajectory.push_back(vector3(c));
    WalkingOut m{};
    set_header(m.header, body_stamp_ns, body_frame);
    m.status = static_cast<std::uint8_t>(out.status);
    m.status_text = const_cast<char*>(gait::to_string(out.status));
    m.fallback = gait::is_fallback(out.status);
    m.solve_time_s = out.solve_time_s;
    m.qp_iterations = out.qp_iterations;
    m.left_stance = out.stance[0];
    m.right_stance = out.stance[1];
    m.left_force_N = vector3(out.wrench[0].force_N);
    m.right_force_N = vector3(out.wrench[1].force_N);
    m.left_ankle_moment_Nm = out.wrench[0].ankle_moment_Nm;
    m.right_ankle_moment_Nm = out.wrench[1].ankle_moment_Nm;
    m.com_reference_m = vector3(out.com_reference_m);
    m.knot_dt_s = out.knot_dt_s;
    view(m.com_trajectory_m, trajectory);
    walking_plans->write(m, now_ns);
    ++summary.walking_plans;
    if (m.fallback) log.warn("walking_mpc_fallback", {{"status", m.status_text}});
  }

  void add_impact_mpcs() {
    for (const char* foot : kFootNames) {
      Impact& i = impacts.emplace_back();
      i.frame = std::string(foot) + "_foot";
      i.tracker = std::make_unique<ImpactMpcTracker>(*cfg.impact_mpc);
      i.plans = std::make_unique<dds::Writer<ImpactOut>>(dp, &plantar_msg_ImpactPlan_desc,
                                                         "rt/plantar/" + i.frame + "/impact_plan",
                                                         dds::QosProfile::kStream);
    }
  }

  // Each foot in swing: its touchdown planned when due and published.
  void run_impact_mpcs(std::int64_t now_ns) {
    for (Impact& i : impacts) {
      if (auto plan = i.tracker->step(1e-9 * static_cast<double>(now_ns))) {
        publish_impact_plan(i, *plan, now_ns);
      }
    }
  }

  void publish_impact_plan(Impact& i, mpc::MpcPlan& plan, std::int64_t now_ns) {
    ImpactOut m{};
    set_header(m.header, now_ns, i.frame);
    m.status = static_cast<std::uint8_t>(plan.status);
    m.status_text = const_cast<char*>(mpc::to_string(plan.status));
    m.pre_impact_velocity_mps = plan.pre_impact_velocity_mps;
    m.dt_s = cfg.impact_mpc->mpc.dt_s;
    m.z_max_m = cfg.impact_mpc->max_penetration_m;
    m.desired_force_N = cfg.impact_mpc->mpc.desired_force_N;
    view(m.z_m, plan.z_m);
    view(m.zdot_mps, plan.zdot_mps);
    view(m.zddot_mps2, plan.zddot_mps2);
    view(m.force_N, plan.force_N);
    i.plans->write(m, now_ns);
    ++summary.impact_plans;
    if (plan.status != mpc::MpcStatus::kOk) {
      log.warn("impact_mpc_failed", {{"foot", i.frame}, {"status", m.status_text}});
    }
  }

  void publish_sole(Sole& s, const SoleOutput& out, std::int64_t now_ns) {
    SoleOut m{};
    set_header(m.header, now_ns, s.frame);
    m.valid = out.valid;
    m.reason = const_cast<char*>(out.reason.c_str());
    if (out.valid) {
      const sole::PoseSolution& p = out.solution;
      m.ankle_reference_m = vector3(p.ankle_position_m);
      m.sole_origin_m = vector3(p.pose.origin_m);
      m.roll_rad = p.pose.orientation.roll_rad;
      m.pitch_rad = p.pose.orientation.pitch_rad;
      m.yaw_rad = p.pose.orientation.yaw_rad;
      m.max_compression_m = p.max_compression_m;
      m.max_displacement_m = p.max_displacement_m;
      m.contact_area_m2 = p.contact_area_m2;
      m.total_force_N = vector3(p.total_force_N);
      m.zmp_x_m = p.zmp_m.x();
      m.zmp_y_m = p.zmp_m.y();
      m.iterations = p.iterations;
    }
    s.estimates->write(m, now_ns);
    ++summary.sole_estimates;
    if (!out.valid) log.warn("sole_step_failed", {{"foot", s.frame}, {"reason", out.reason}});
  }

  void add_foot(const NodeConfig& n) {
    Foot& foot = feet[{n.bus, n.id}];
    foot.frame = n.foot + "_foot";
    foot.tracker = std::make_unique<FootContactTracker>(*cfg.softfoot->foot, *cfg.softfoot);
    if (!cfg.softfoot->calibration_dir.empty()) {
      std::filesystem::create_directories(cfg.softfoot->calibration_dir);
      const auto file = cfg.softfoot->calibration_dir / (foot.frame + "_calibration.toml");
      const bool loaded = foot.tracker->use_calibration_file(file.string());
      log.info("softfoot_calibration", {{"foot", n.foot}, {"file", file.string()},
                                        {"loaded", loaded ? "yes" : "no"},
                                        {"note", foot.tracker->calibration_note()}});
    }
    foot.contact = std::make_unique<dds::Writer<Contact>>(dp, &plantar_msg_FootContact_desc,
                                                          "rt/plantar/" + foot.frame + "/contact",
                                                          dds::QosProfile::kStream);
    for (int k = 0; k < softfoot::kPadCount; ++k) {
      foot.pad_frames[k] = foot.frame + "_" + kPadNames[k];
      foot.wrenches[k] = std::make_unique<dds::Writer<Wrench>>(
          dp, &geometry_msgs_msg_dds__WrenchStamped__desc,
          "rt/plantar/" + foot.frame + "/" + kPadNames[k] + "/wrench", dds::QosProfile::kStream);
    }
  }

  // The estimate on the foot's FootContact topic and as one WrenchStamped_ per pad (the vertical
  // force, up; no torque: the pads are frictionless points in the sagittal model).
  void publish_foot(Foot& foot, const softfoot::SoftFootEstimate& e, std::int64_t frame_ns) {
    std::vector<char*> names;
    for (const char* n : kPadNames) names.push_back(const_cast<char*>(n));
    std::vector<double> forces(e.forces.contact_N.begin(), e.forces.contact_N.end());
    Contact c{};
    set_header(c.header, frame_ns, foot.frame);
    view(c.body, names);
    view(c.normal_force_N, forces);
    c.tendon_tension_N = e.forces.tendon_N;
    c.load_N = e.forces.load_N;
    c.cop_x_m = e.forces.cop_x_m;
    c.contact_body = e.has_forces && e.forces.contact_phalanx > 0
                         ? softfoot::kFirstFasciaPad + e.forces.contact_phalanx - 1
                         : -1;
    c.valid = e.valid;
    c.reason = const_cast<char*>(e.valid ? "" : softfoot::status_name(e.status));
    c.age_s = e.age_s;
    foot.contact->write(c, frame_ns);
    ++summary.foot_contacts;
    if (!e.has_forces) return;
    for (int k = 0; k < softfoot::kPadCount; ++k) {
      Wrench w{};
      set_header(w.header, frame_ns, foot.pad_frames[k]);
      w.wrench.force.z = e.forces.contact_N[k];
      foot.wrenches[k]->write(w, frame_ns);
    }
  }

  void publish_imu(const std::string& foot, int k, const double* q, std::int64_t frame_ns) {
    const auto key = std::make_pair(foot, k);
    auto writer = imu_writers.find(key);
    if (writer == imu_writers.end()) return;
    std::int64_t& next_ns = imu_next_publish_ns[key];
    if (frame_ns < next_ns) return;  // at most daemon.imu_publish_hz per IMU
    const std::int64_t period_ns = 1000000000 / cfg.daemon.imu_publish_hz;
    next_ns = next_ns + period_ns >= frame_ns ? next_ns + period_ns : frame_ns + period_ns;
    Imu m{};
    set_header(m.header, frame_ns, imu_frames[key]);
    m.orientation = {q[1], q[2], q[3], q[0]};  // x, y, z, w
    m.angular_velocity_covariance[0] = -1;     // not provided (ROS convention)
    m.linear_acceleration_covariance[0] = -1;
    // Stamped with the frame's time: Cyclone then reads no clock (a system call per sample in
    // User-Mode Linux, 13 per frame here).
    writer->second->write(m, frame_ns);
    ++summary.imu_samples;
  }

  void note_latency(std::int64_t frame_ns, std::int64_t now_ns) {
    if (opt.replay_log || frame_ns <= 0 || now_ns <= 0) return;
    latencies_us.add(static_cast<double>(now_ns - frame_ns) / 1000.0);
  }

  // ---- the tick ---------------------------------------------------------------------------
  void tick(std::int64_t now_ns) {
    supervisor.poll(now_ns);
    take_commands(now_ns);
    take_requests();
    take_param_requests(now_ns);
    expire_param_requests(now_ns);
    gate.expire(now_ns);
    take_stance_references();
    run_soles(now_ns);
    run_walking_mpc(now_ns);
    run_impact_mpcs(now_ns);
    enable_on_start(now_ns);
    run_locomotion(now_ns);
    if (!opt.replay_log) send_commands(now_ns);
    flush_tx();
    publish_health(now_ns);
    // Every 100 ms, not every tick: a write per tick is 1000 system calls a second to the log
    // file system (costly on a NUC's SD card as in User-Mode Linux). A crash loses <= 100 ms.
    if (recorder && now_ns - last_flush_ns >= 100000000) {
      flush_recorder();
      last_flush_ns = now_ns;
    }
    if (now_ns - last_memory_ns >= kMemoryPeriodNs) log_memory(now_ns);
  }

  // A frame the log lost (a full disk) is counted and said once per episode, not hidden.
  void flush_recorder() {
    const bool ok = recorder->flush();
    if (ok == recording_ok) return;
    recording_ok = ok;
    const std::string unrecorded = std::to_string(recorder->frames_unrecorded());
    if (!ok) {
      log.error("recording_failed",
                {{"error", recorder->error()}, {"frames_unrecorded", unrecorded}});
    } else {
      log.info("recording_resumed", {{"frames_unrecorded", unrecorded}});
    }
  }

  // Every minute: RSS and the heap in use (a soak tells a leak from allocator caching by them).
  // RSS split into anonymous and file-backed pages, and the heap as the allocator holds it from
  // the system, so that a slope in RSS can be put down to one of them.
  static constexpr std::int64_t kMemoryPeriodNs = 60'000'000'000;
  void log_memory(std::int64_t now_ns) {
    const bool first = last_memory_ns == 0;
    last_memory_ns = now_ns;
    if (first) return;  // the start: the period begins
    const long heap_kb = heap_in_use_kb();
    if (summary.heap_kb_1min < 0) summary.heap_kb_1min = heap_kb;
    log.info("memory", {{"rss_kb", std::to_string(status_kb("VmRSS"))},
                        {"rss_anon_kb", std::to_string(status_kb("RssAnon"))},
                        {"rss_file_kb", std::to_string(status_kb("RssFile"))},
                        {"heap_kb", std::to_string(heap_kb)},
                        {"heap_held_kb", std::to_string(heap_held_kb())}});
  }
  // mallinfo2 sums every arena (Cyclone DDS's threads allocate from their own).
  static long heap_in_use_kb() {
    const struct mallinfo2 m = mallinfo2();
    return static_cast<long>((m.uordblks + m.hblkhd) / 1024);
  }
  static long heap_held_kb() {
    const struct mallinfo2 m = mallinfo2();
    return static_cast<long>((m.arena + m.hblkhd) / 1024);
  }
  // A "Field: N kB" line of /proc/self/status, -1 if absent.
  static long status_kb(const std::string& field) {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind(field + ":", 0) == 0) return std::atol(line.c_str() + field.size() + 1);
    }
    return -1;
  }

  // Every command waiting since the last tick, merged joint by joint (the newest value wins)
  // and checked once: samples that queued up during a stall are superseded, not a burst that
  // trips the rate limit.
  void take_commands(std::int64_t now_ns) {
    JointCommandView merged;
    const auto slot_of = [&](const std::string& name) {
      const auto it = std::find(merged.names.begin(), merged.names.end(), name);
      if (it != merged.names.end()) return static_cast<std::size_t>(it - merged.names.begin());
      merged.names.push_back(name);
      merged.position_rad.push_back(0);
      merged.velocity_rad_s.push_back(0);
      merged.torque_ff_Nm.push_back(0);
      return merged.names.size() - 1;
    };
    const int taken = commands.take([&](const Command& c, const dds_sample_info_t&) {
      const JointCommandView v = view_of(c);
      if (!CommandGate::well_formed(v)) {  // rejected and reported on its own
        for (const Rejection& r : gate.apply(v, now_ns)) report_rejection(r, now_ns);
        return;
      }
      for (std::size_t i = 0; i < v.names.size(); ++i) {
        const std::size_t k = slot_of(v.names[i]);
        merged.position_rad[k] = v.position_rad[i];
        merged.velocity_rad_s[k] = v.velocity_rad_s.empty() ? 0.0 : v.velocity_rad_s[i];
        merged.torque_ff_Nm[k] = v.torque_ff_Nm.empty() ? 0.0 : v.torque_ff_Nm[i];
      }
    });
    if (taken == 0) return;
    for (const Rejection& r : gate.apply(merged, now_ns)) report_rejection(r, now_ns);
  }

  static JointCommandView view_of(const Command& c) {
    JointCommandView v;
    for (std::uint32_t i = 0; i < c.name._length; ++i) v.names.emplace_back(c.name._buffer[i]);
    v.position_rad.assign(c.position_rad._buffer, c.position_rad._buffer + c.position_rad._length);
    v.velocity_rad_s.assign(c.velocity_rad_s._buffer,
                            c.velocity_rad_s._buffer + c.velocity_rad_s._length);
    v.torque_ff_Nm.assign(c.torque_ff_Nm._buffer, c.torque_ff_Nm._buffer + c.torque_ff_Nm._length);
    return v;
  }

  void report_rejection(const Rejection& r, std::int64_t now_ns) {
    Rejected m{};
    static const std::string frame = "plantar";
    set_header(m.header, now_ns, frame);
    m.joint = const_cast<char*>(r.joint.c_str());
    m.reason = const_cast<char*>(r.reason.c_str());
    rejections.write(m);
    if (NodeStatus* s = supervisor.find_joint(r.joint)) {
      supervisor.set_alarm(*s, "command rejected: " + r.reason);
    }
    log.warn("command_rejected", {{"joint", r.joint}, {"reason", r.reason}});
  }

  void take_requests() {
    requests.take([&](const Request& r, const dds_sample_info_t&) {
      const std::string bus = r.bus;
      for (NodeStatus& s : supervisor.nodes()) {
        const bool bus_ok = bus.empty() || s.config->bus == bus;
        const bool node_ok =
            r.node_id == 0 ? s.config->kind == NodeKind::kMotorDriver : s.config->id == r.node_id;
        if (bus_ok && node_ok && r.command >= 1 && r.command <= 5) {
          send_control(s, static_cast<can::Command>(r.command));
        }
      }
    });
  }

  // ---- parameters: DDS rt/plantar/param_request <-> CAN ParamRequest / ParamResponse ---------
  void take_param_requests(std::int64_t now_ns) {
    param_requests.take([&](const ParamIn& r, const dds_sample_info_t&) {
      NodeStatus* node = nullptr;
      for (NodeStatus& s : supervisor.nodes()) {
        if (s.config->bus == r.bus && s.config->id == r.node_id) node = &s;
      }
      if (node == nullptr || !node->alive || opt.replay_log || r.value_type > 3) {
        answer_param(r.bus, r.node_id, r.index, r.request_id, kParamNoSuchNode, 0, 0, now_ns);
        return;
      }
      const auto key = std::make_pair(node->config->bus, static_cast<int>(node->config->id));
      const std::uint8_t sequence = param_sequences[key]++ & 0x7U;
      can::ParamRequest m{};
      m.operation = r.write ? can::Operation::kWrite : can::Operation::kRead;
      m.value_type = static_cast<can::ValueType>(r.value_type);
      m.sequence = sequence;
      m.index = r.index;
      m.subindex = r.subindex;
      m.value_raw = r.value_raw;
      send(supervisor.bus_index(*node), m, node->config->id);
      pending_params.push_back({node->config->bus, node->config->id, sequence, r.index,
                                r.request_id, now_ns + kParamTimeoutNs});
      log.info("param_request", {{"bus", node->config->bus},
                                 {"node", std::to_string(node->config->id)},
                                 {"index", std::to_string(r.index)},
                                 {"write", r.write ? "yes" : "no"}});
    });
  }

  void on_param_response(const NodeStatus& node, const can::Frame& f, std::int64_t now_ns) {
    can::ParamResponse m{};
    if (!can::decode(f, m).ok()) return;
    for (auto it = pending_params.begin(); it != pending_params.end(); ++it) {
      if (it->bus == node.config->bus && it->node_id == node.config->id &&
          it->sequence == m.sequence && it->index == m.index) {
        answer_param(it->bus, it->node_id, it->index, it->request_id,
                     static_cast<std::uint8_t>(m.result), static_cast<std::uint8_t>(m.value_type),
                     m.value_raw, now_ns);
        pending_params.erase(it);
        return;
      }
    }
  }

  void expire_param_requests(std::int64_t now_ns) {
    for (auto it = pending_params.begin(); it != pending_params.end();) {
      if (now_ns < it->deadline_ns) {
        ++it;
        continue;
      }
      answer_param(it->bus, it->node_id, it->index, it->request_id, kParamNoAnswer, 0, 0, now_ns);
      it = pending_params.erase(it);
    }
  }

  void answer_param(const std::string& bus, std::uint8_t node_id, std::uint16_t index,
                    std::uint32_t request_id, std::uint8_t result, std::uint8_t type,
                    std::uint32_t raw, std::int64_t now_ns) {
    ParamOut m{};
    static const std::string frame = "plantar";
    set_header(m.header, now_ns, frame);
    m.bus = const_cast<char*>(bus.c_str());
    m.node_id = node_id;
    m.index = index;
    m.result = result;
    m.value_type = type;
    m.value_raw = raw;
    m.request_id = request_id;
    m.reason = const_cast<char*>(param_result_name(result));
    param_responses.write(m);
  }

  void enable_on_start(std::int64_t now_ns) {
    if (!cfg.daemon.enable_on_start) return;
    for (NodeStatus& s : supervisor.nodes()) {
      if (s.config->kind != NodeKind::kMotorDriver) continue;
      EnableRetry& retry = enable_retry[{s.config->bus, s.config->id}];
      if (retry.due(episode(s), s.alive, s.drive_state, now_ns)) {
        send_control(s, can::Command::kEnable);
      }
    }
  }

  void send_control(const NodeStatus& s, can::Command command) {
    can::NodeControl m{};
    m.alive_counter = control_counters[{s.config->bus, s.config->id}].next();
    m.command = command;
    send(supervisor.bus_index(s), m, s.config->id);
    log.info("node_control", {{"bus", s.config->bus},
                              {"node", std::to_string(s.config->id)},
                              {"command", std::to_string(static_cast<int>(command))}});
  }

  // ---- the walking stack ([locomotion]) ------------------------------------------------------
  void run_locomotion(std::int64_t now_ns) {
    if (!locomotion) return;
    std::array<LocomotionJointSample, locomotion::kJoints> joints{};
    for (int k = 0; k < locomotion::kJoints; ++k) {
      const NodeStatus* s = supervisor.find_joint(locomotion->joints()[k]);
      if (s == nullptr) continue;
      joints[k] = {s->position_rad, s->velocity_rad_s,
                   s->alive && s->has_feedback &&
                       s->drive_state == static_cast<std::uint8_t>(can::State::kOperationEnabled)};
    }
    const std::string phase = locomotion->counters().phase;
    locomotion_active = locomotion->tick(now_ns, joints);
    if (locomotion_log && locomotion->started() && (now_ns - last_locomotion_log_ns) >= 10000000) {
      last_locomotion_log_ns = now_ns;
      write_locomotion_row(now_ns);
    }
    if (locomotion->counters().phase != phase) {
      log.info("locomotion", {{"phase", locomotion->counters().phase},
                              {"reason", locomotion->counters().safe_reason}});
    }
  }

  void write_locomotion_row(std::int64_t now_ns) {
    const locomotion::LocomotionOutput& o = locomotion->output();
    const estimation::FloatingBaseEstimate& e = o.estimate;
    const RollPitchYaw<double> rpy = rpy_from_rotation(e.rotation);
    *locomotion_log << static_cast<double>(now_ns) * 1e-9 << ',' << o.plan_time_s << ','
                    << locomotion::to_string(o.phase) << ',' << e.position_m.x() << ',' << e.position_m.y()
                    << ',' << e.position_m.z() << ',' << e.velocity_mps.x() << ',' << e.velocity_mps.y() << ','
                    << e.velocity_mps.z() << ',' << rpy.roll_rad << ',' << rpy.pitch_rad << ',' << o.contact[0] << ','
                    << o.contact[1] << ',' << o.control.reference.position_m.x() << ','
                    << o.control.reference.position_m.y() << ',' << o.control.reference.zmp_m.x() << ','
                    << o.control.reference.zmp_m.y() << ',' << static_cast<int>(o.control.mpc_status) << '\n';
  }

  // The slot's impedance target when the walking stack drives this joint.
  std::optional<can::JointImpedanceTarget> impedance_target(const NodeStatus& s) const {
    if (!locomotion_active) return std::nullopt;
    const auto& names = locomotion->joints();
    const auto it = std::find(names.begin(), names.end(), s.config->joint);
    if (it == names.end()) return std::nullopt;
    return locomotion->targets()[static_cast<std::size_t>(it - names.begin())];
  }

  void send_impedance_group(std::size_t bus, int group, const std::array<const NodeStatus*, 6>& slots) {
    std::array<std::optional<can::JointImpedanceTarget>, can::kJointGroupSlots> targets{};
    bool any = false;
    for (std::size_t k = 0; k < slots.size(); ++k) {
      if (slots[k] == nullptr) continue;
      targets[k] = impedance_target(*slots[k]);
      any = any || targets[k].has_value();
    }
    if (!any) return;
    can::JointCommandGroup g{};
    const can::ImpedanceGroupResult r = can::make_impedance_group(targets, g);
    summary.locomotion_fields_clamped += r.clamped_fields;
    if (!r.status.ok()) {
      log.error("impedance_refused", {{"bus", cfg.buses[bus].name}});
      return;
    }
    g.alive_counter = group_counters[{cfg.buses[bus].name, group}].next();
    send(bus, g, static_cast<std::uint8_t>(group));
  }

  void send_commands(std::int64_t now_ns) {
    for (std::size_t b = 0; b < cfg.buses.size(); ++b) {
      std::map<int, std::array<const NodeStatus*, 6>> groups;
      for (const NodeStatus& s : supervisor.nodes()) {
        if (s.config->bus != cfg.buses[b].name || s.config->kind != NodeKind::kMotorDriver)
          continue;
        if (!commandable(s)) continue;
        groups[(s.config->id - 1) / 6 + 1][static_cast<std::size_t>((s.config->id - 1) % 6)] = &s;
      }
      for (const auto& [group, slots] : groups) {
        if (cfg.buses[b].fd && locomotion_active) {
          send_impedance_group(b, group, slots);
        } else if (cfg.buses[b].fd) {
          send_group(b, group, slots);
        } else {
          for (const NodeStatus* s : slots) {
            if (s != nullptr) send_single(b, *s);
          }
        }
      }
    }
    (void)now_ns;
  }

  // A drive that is (or is about to be) enabled gets its hold or target every tick from the
  // moment the enable goes out, not from the status that confirms it 10 ms or more later: the
  // driver's command timeout (100 ms) runs from the enable, and a loaded host must not trip it.
  // A drive not yet enabled rejects the commands (harmlessly, and counts them).
  bool commandable(const NodeStatus& s) const {
    if (!s.alive) return false;
    const auto state = static_cast<can::State>(s.drive_state);
    if (state == can::State::kOperationEnabled || state == can::State::kSwitchedOn ||
        state == can::State::kReadyToSwitchOn) {
      return true;
    }
    const auto it = enable_retry.find({s.config->bus, s.config->id});
    return state == can::State::kSwitchOnDisabled && it != enable_retry.end() &&
           it->second.sent(episode(s));
  }

  void fill_slot(can::JointCommandGroup& g, std::size_t slot, const JointTarget& t) {
    float* fields[6][3] = {{&g.j0_position_rad, &g.j0_velocity_rad_s, &g.j0_torque_ff_Nm},
                           {&g.j1_position_rad, &g.j1_velocity_rad_s, &g.j1_torque_ff_Nm},
                           {&g.j2_position_rad, &g.j2_velocity_rad_s, &g.j2_torque_ff_Nm},
                           {&g.j3_position_rad, &g.j3_velocity_rad_s, &g.j3_torque_ff_Nm},
                           {&g.j4_position_rad, &g.j4_velocity_rad_s, &g.j4_torque_ff_Nm},
                           {&g.j5_position_rad, &g.j5_velocity_rad_s, &g.j5_torque_ff_Nm}};
    *fields[slot][0] = static_cast<float>(t.position_rad);
    *fields[slot][1] = static_cast<float>(t.velocity_rad_s);
    *fields[slot][2] = static_cast<float>(t.torque_ff_Nm);
  }

  void send_group(std::size_t bus, int group, const std::array<const NodeStatus*, 6>& slots) {
    can::JointCommandGroup g{};
    g.mode = can::Mode::kPosition;
    bool any = false;
    for (std::size_t k = 0; k < slots.size(); ++k) {
      if (slots[k] == nullptr) continue;
      const JointTarget* t = gate.target(slots[k]->config->joint);
      if (t == nullptr || (!t->commanded && !t->holding_latched)) continue;
      fill_slot(g, k, *t);
      any = true;
    }
    if (!any) return;
    g.alive_counter = group_counters[{cfg.buses[bus].name, group}].next();
    send(bus, g, static_cast<std::uint8_t>(group));
  }

  void send_single(std::size_t bus, const NodeStatus& s) {
    const JointTarget* t = gate.target(s.config->joint);
    if (t == nullptr || (!t->commanded && !t->holding_latched)) return;
    can::MotorCommand m{};
    m.mode = can::Mode::kPosition;
    m.position_rad = static_cast<float>(t->position_rad);
    m.velocity_rad_s = static_cast<float>(t->velocity_rad_s);
    m.torque_ff_Nm = static_cast<float>(t->torque_ff_Nm);
    m.alive_counter = command_counters[{s.config->bus, s.config->id}].next();
    send(bus, m, s.config->id);
  }

  template <typename Message>
  void send(std::size_t bus, const Message& m, std::uint8_t node) {
    if (opt.replay_log) return;
    can::Frame f{};
    if (!can::encode(m, f, node).ok()) {
      log.error("encode_failed", {{"message", std::string(Message::kInfo.name)}});
      return;
    }
    if (!cfg.buses[bus].fd && f.length <= 8) {
      f.fd = false;
      f.bit_rate_switch = false;
    }
    pending_tx[bus].push_back(f);
  }

  // One sendmmsg per bus and tick (a system call costs ~70 us in User-Mode Linux). What the
  // kernel does not take at once the bus queues or drops; its counters go into the summary.
  void flush_tx() {
    for (std::size_t b = 0; b < pending_tx.size() && b < buses.size(); ++b) {
      std::vector<can::Frame>& frames = pending_tx[b];
      if (frames.empty()) continue;
      buses[b]->send_batch(frames.data(), frames.size());
      if (recorder) {
        for (const can::Frame& f : frames) {
          recorder->record({f, 0, tick_realtime_ns}, cfg.buses[b].interface);
        }
      }
      frames.clear();
    }
  }

  void publish_health(std::int64_t now_ns) {
    const bool periodic = now_ns - last_health_ns >= 1000000000;
    for (NodeStatus& s : supervisor.nodes()) {
      if (!s.changed && !periodic) continue;
      Health h{};
      static const std::string frame = "plantar";
      set_header(h.header, now_ns, frame);
      h.bus = const_cast<char*>(s.config->bus.c_str());
      h.node_id = s.config->id;
      h.node_type = s.config->kind == NodeKind::kMotorDriver ? 1 : 2;
      h.node_state = static_cast<std::uint8_t>(s.node_state);
      h.drive_state = s.drive_state;
      h.alive = s.alive;
      h.firmware_version = const_cast<char*>(s.firmware_version.c_str());
      h.fault_code = s.fault_code;
      h.alarm = const_cast<char*>(s.alarm.c_str());
      health.write(h);
      ++summary.health_samples;
      if (s.changed) {
        log.info("node", {{"bus", s.config->bus},
                          {"node", std::to_string(s.config->id)},
                          {"alive", s.alive ? "yes" : "no"},
                          {"state", std::to_string(static_cast<int>(s.node_state))},
                          {"drive", std::to_string(s.drive_state)},
                          {"fault", std::to_string(s.fault_code)},
                          {"reboots", std::to_string(s.reboots)},
                          {"alarm", s.alarm}});
      }
      s.changed = false;
    }
    if (periodic) last_health_ns = now_ns;
  }

  // ---- the loops --------------------------------------------------------------------------
  void open_buses() {
    for (std::size_t b = 0; b < cfg.buses.size(); ++b) {
      can::SocketCanOptions o;
      o.fd_frames = cfg.buses[b].fd;
      auto bus = std::make_unique<can::SocketCanBus>(cfg.buses[b].interface, o);
      if (const std::error_code ec = bus->open()) {
        throw std::runtime_error("bus " + cfg.buses[b].name + " (" + cfg.buses[b].interface +
                                 "): " + ec.message());
      }
      bus->on_frame([this, b](const can::TimedFrame& f) {
        // Frame time at the log's resolution (candump -l: microseconds), so that a replay of
        // the log reproduces the live run's outputs bit for bit, stamps included.
        can::TimedFrame t = f;
        t.timestamp_ns -= t.timestamp_ns % 1000;
        // Lock-step: the simulated time of the last SimClock (the frames of a period come
        // before the SimClock that closes it): deterministic, unlike the kernel's stamp.
        if (opt.lockstep) t.timestamp_ns = std::max<std::int64_t>(sim_clock_us, 0) * 1000;
        on_frame(b, t, t.timestamp_ns);
      });
      if (const std::error_code ec = loop.add(*bus))
        throw std::runtime_error("epoll: " + ec.message());
      buses.push_back(std::move(bus));
      log.info("bus_open", {{"bus", cfg.buses[b].name}, {"interface", cfg.buses[b].interface}});
    }
  }

  void run_live(const volatile std::sig_atomic_t& stop, double duration_s) {
    open_buses();
    pending_tx.resize(buses.size());
    systemd_notify("READY=1");
    const auto period = std::chrono::nanoseconds(1000000000 / cfg.daemon.tick_hz);
    RealtimeClock clock;
    const auto start = clock.steady();
    auto next_tick = start;
    auto last_tick = start;
    auto next_watchdog = start;
    const auto watchdog = systemd_watchdog_period();
    // One clock read per iteration (each is a system call in User-Mode Linux): the read after
    // the sockets are drained is the publish time and the next iteration's `now`.
    auto now = start;
    while (!stop) {
      if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
      if (now >= next_tick) {
        note_tick_gap(now - last_tick);
        last_tick = now;
        tick_realtime_ns = clock.realtime_ns(now);
        tick(tick_realtime_ns);
        ++summary.ticks;
        next_tick += period;
        if (next_tick < now) {  // overrun: skip, do not burst
          summary.ticks_skipped += static_cast<std::uint64_t>((now - next_tick) / period) + 1;
          next_tick = now + period;
        }
      }
      if (watchdog && now >= next_watchdog) {
        systemd_notify("WATCHDOG=1");
        next_watchdog = now + *watchdog / 2;
      }
      const auto wait = std::chrono::duration_cast<std::chrono::microseconds>(next_tick - now);
      loop.run_once_us(std::max(std::chrono::microseconds{0}, wait), now);
      ++summary.loop_wakes;
      now = clock.read();
      publish_joint_states(clock.realtime_ns(now));
    }
    systemd_notify("STOPPING=1");
    collect_bus_stats();
  }

  void collect_bus_stats() {
    for (std::size_t b = 0; b < buses.size(); ++b) {
      const can::BusStats& st = buses[b]->stats();
      log.info("bus_stats",
               {{"bus", cfg.buses[b].name},
                {"rx_frames", std::to_string(st.rx_frames)},
                {"rx_kernel_drops", std::to_string(st.rx_kernel_drops)},
                {"tx_frames", std::to_string(st.tx_frames)},
                {"tx_congestion", std::to_string(st.tx_congestion)},
                {"tx_dropped", std::to_string(st.tx_dropped_queue_full + st.tx_dropped_link_down +
                                              st.tx_invalid)},
                {"link", std::string(can::to_string(buses[b]->link_state()))}});
      summary.frames_tx += st.tx_frames;
      summary.frames_lost +=
          st.rx_kernel_drops + st.tx_dropped_queue_full + st.tx_dropped_link_down + st.tx_invalid;
    }
  }

  // Lock-step (DESIGN.md §9.2, PX4 SITL's lockstep): each SimClock frame closes a simulated
  // period, so every frame of it has been handled; the tick runs at that time, its commands go
  // out, then SimTickDone on every bus lets the simulator advance. The wall clock is not read
  // for the robot's time; a simulator silent for 10 s of wall time ends the run.
  void run_lockstep(const volatile std::sig_atomic_t& stop, double duration_s) {
    bus_clock_us.assign(cfg.buses.size(), -1);
    pending_rx.resize(cfg.buses.size());
    open_buses();
    pending_tx.resize(buses.size());
    systemd_notify("READY=1");
    std::int64_t ticked_us = -1, start_us = -1;
    auto last_clock = std::chrono::steady_clock::now();
    while (!stop) {
      loop.run_once_us(std::chrono::microseconds(100000));
      ++summary.loop_wakes;
      const std::int64_t period_us = *std::min_element(bus_clock_us.begin(), bus_clock_us.end());
      if (period_us == ticked_us || period_us < 0) {
        if (std::chrono::steady_clock::now() - last_clock > std::chrono::seconds(10)) {
          log.error("lockstep_silent", {{"sim_time_us", std::to_string(period_us)}});
          break;
        }
        continue;
      }
      last_clock = std::chrono::steady_clock::now();
      if (start_us < 0) start_us = period_us;
      ticked_us = sim_clock_us = period_us;
      if (recorder) record_pending_rx();
      tick_realtime_ns = period_us * 1000;
      tick(tick_realtime_ns);
      ++summary.ticks;
      can::SimTickDone done{};
      done.sim_time_us = static_cast<std::uint64_t>(period_us);
      for (std::size_t b = 0; b < buses.size(); ++b) send(b, done, 0);
      flush_tx();
      publish_joint_states(tick_realtime_ns);
      if (duration_s > 0 && static_cast<double>(period_us - start_us) * 1e-6 >= duration_s) break;
    }
    systemd_notify("STOPPING=1");
    collect_bus_stats();
  }

  void note_tick_gap(std::chrono::steady_clock::duration gap) {
    const double gap_ms = std::chrono::duration<double, std::milli>(gap).count();
    summary.longest_tick_gap_ms = std::max(summary.longest_tick_gap_ms, gap_ms);
    if (gap_ms < kLongTickGapMs) return;
    ++summary.long_tick_gaps;
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", gap_ms);
    log.warn("tick_gap", {{"ms", text}});
  }

  void run_replay(const volatile std::sig_atomic_t& stop) {
    const can::LogReadResult log_file = can::read_log_file(opt.replay_log->string());
    if (!log_file.errors.empty() && log_file.records.empty()) {
      throw std::runtime_error("replay: " + opt.replay_log->string() + ": " +
                               log_file.errors.front().message);
    }
    for (const auto& e : log_file.errors) {
      log.warn("replay_bad_line", {{"line", std::to_string(e.line_number)}, {"error", e.message}});
    }
    std::map<std::string, std::size_t> bus_of;
    for (std::size_t b = 0; b < cfg.buses.size(); ++b) bus_of[cfg.buses[b].interface] = b;
    const auto period_ns = std::int64_t{1000000000} / cfg.daemon.tick_hz;
    const auto wall_start = std::chrono::steady_clock::now();
    std::int64_t first_ns =
        log_file.records.empty() ? 0 : log_file.records.front().frame.timestamp_ns;
    std::int64_t next_tick_ns = first_ns;
    for (const can::LogRecord& r : log_file.records) {
      if (stop) break;
      while (r.frame.timestamp_ns >= next_tick_ns) {
        tick(next_tick_ns);
        next_tick_ns += period_ns;
      }
      if (opt.replay_speed > 0) {
        const auto due =
            wall_start +
            std::chrono::nanoseconds(static_cast<std::int64_t>(
                static_cast<double>(r.frame.timestamp_ns - first_ns) / opt.replay_speed));
        std::this_thread::sleep_until(due);
      }
      const auto it = bus_of.find(r.interface_name);
      if (it == bus_of.end()) continue;  // a bus this configuration does not have
      on_frame(it->second, r.frame, r.frame.timestamp_ns);
      --summary.frames_rx;  // counted as replayed, below
      ++replayed;
    }
    tick(next_tick_ns);
    summary.frames_rx = replayed;
    summary.frames_tx = 0;  // a replay sends nothing
  }

  const PlantardConfig& cfg;
  DaemonOptions opt;
  Logger& log;
  NodeSupervisor supervisor;
  CommandGate gate;
  std::optional<Recorder> recorder;
  bool recording_ok = true;
  dds::Participant dp;
  dds::Writer<JointState> joint_states;
  dds::Writer<Health> health;
  dds::Writer<Rejected> rejections;
  dds::Reader<Command> commands;
  dds::Reader<Request> requests;
  dds::Reader<ParamIn> param_requests;
  dds::Writer<ParamOut> param_responses;
  std::vector<PendingParam> pending_params;
  std::map<std::pair<std::string, int>, std::uint8_t> param_sequences;
  std::map<std::pair<std::string, int>, std::unique_ptr<dds::Writer<Imu>>> imu_writers;
  std::map<std::pair<std::string, int>, std::string> imu_frames;
  std::map<std::pair<std::string, int>, std::int64_t> imu_next_publish_ns;
  std::map<std::pair<std::string, int>, Foot> feet;                         // by bus and node id
  std::vector<Sole> soles;                                                  // left, right
  std::array<std::unique_ptr<dds::Reader<StanceIn>>, 2> stance_references;  // left, right
  std::unique_ptr<WalkingMpcTracker> walking;
  std::unique_ptr<dds::Reader<BodyIn>> body_states;
  std::unique_ptr<dds::Writer<WalkingOut>> walking_plans;
  std::string body_frame;  // the last BodyState's frame_id and stamp (the plan's)
  std::int64_t body_stamp_ns = 0;
  std::vector<Impact> impacts;  // left, right
  std::unique_ptr<LocomotionBridge> locomotion;
  bool locomotion_active = false;  // this tick's group commands are the stack's (impedance)
  std::optional<std::ofstream> locomotion_log;
  std::int64_t last_locomotion_log_ns = 0;
  std::int64_t sim_clock_us = -1;  // lock-step: the period being ticked, -1 before the first
  std::vector<std::int64_t> bus_clock_us;                // each bus's latest SimClock
  std::vector<std::vector<can::TimedFrame>> pending_rx;  // lock-step: the period's frames
  std::vector<std::string> joint_names;
  std::vector<std::set<std::uint8_t>> cycle_seen;
  std::vector<std::unique_ptr<can::SocketCanBus>> buses;
  can::CanEventLoop loop;
  std::map<std::pair<std::string, int>, can::E2eCounter> group_counters;
  std::map<std::pair<std::string, int>, can::E2eCounter> command_counters;
  std::map<std::pair<std::string, int>, can::E2eCounter> control_counters;
  std::map<std::pair<std::string, int>, EnableRetry> enable_retry;
  LatencyHistogram latencies_us;  // fixed memory
  std::int64_t last_health_ns = 0;
  std::int64_t last_flush_ns = 0;
  std::int64_t last_memory_ns = 0;
  std::vector<std::vector<can::Frame>> pending_tx;  // per bus, sent at the end of a tick
  std::int64_t tick_realtime_ns = 0;
  PendingJointStates pending_states;
  std::uint64_t replayed = 0;
  DaemonSummary summary;
};

Daemon::Daemon(const PlantardConfig& config, const DaemonOptions& options, Logger& log)
    : impl_(std::make_unique<Impl>(config, options, log)) {}

Daemon::~Daemon() = default;

DaemonSummary Daemon::run(const volatile std::sig_atomic_t& stop) {
  Impl& d = *impl_;
  if (d.opt.realtime_priority > 0) {
    sched_param p{};
    p.sched_priority = d.opt.realtime_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0 || mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      d.log.warn("realtime_unavailable", {{"priority", std::to_string(p.sched_priority)}});
    }
  }
  // PRIO_PROCESS with 0 is the calling thread under Linux (NPTL): the loop, not the DDS threads.
  if (d.opt.nice != 0) {
    if (setpriority(PRIO_PROCESS, 0, d.opt.nice) != 0) {
      d.log.warn("nice_unavailable", {{"nice", std::to_string(d.opt.nice)}});
    } else {
      d.log.info("nice", {{"nice", std::to_string(d.opt.nice)}});
    }
  }
  const auto wall_start = std::chrono::steady_clock::now();
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  if (d.opt.replay_log) {
    d.run_replay(stop);
  } else if (d.opt.lockstep) {
    d.run_lockstep(stop, d.opt.duration_s);
  } else {
    d.run_live(stop, d.opt.duration_s);
  }
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  DaemonSummary s = d.summary;
  s.duration_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const auto cpu = [](const rusage& r) {
    return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  };
  s.cpu_share = s.duration_s > 0 ? (cpu(after) - cpu(before)) / s.duration_s : 0;
  s.latency_us_median = d.latencies_us.percentile(0.5);
  s.latency_us_p99 = d.latencies_us.percentile(0.99);
  s.nodes_configured = static_cast<int>(d.supervisor.nodes().size());
  for (const NodeStatus& n : d.supervisor.nodes()) {
    const bool enabled = n.config->kind != NodeKind::kMotorDriver ||
                         n.drive_state == static_cast<std::uint8_t>(can::State::kOperationEnabled);
    if (n.alive && n.node_state == can::NodeState::kOperational && enabled) ++s.nodes_operational;
    s.node_losses += static_cast<int>(n.losses);
    s.node_reboots += static_cast<int>(n.reboots);
    s.e2e_crc_errors += n.e2e_crc_errors;
    s.e2e_repeated += n.e2e_repeated;
    s.e2e_wrong_sequence += n.e2e_wrong_sequence;
  }
  s.heap_kb_end = Impl::heap_in_use_kb();
  if (d.locomotion) {
    const LocomotionCounters& c = d.locomotion->counters();
    s.locomotion_steps = c.steps;
    s.locomotion_deadline_misses = c.deadline_misses;
    s.locomotion_step_us_max = c.step_us_max;
    s.locomotion_targets_clamped = c.targets_clamped;
    s.trunk_imu_frames = c.imu_frames;
    s.trunk_imu_refused = c.imu_frames_refused;
    s.locomotion_phase = c.phase;
    s.locomotion_safe_reason = c.safe_reason;
  }
  s.commands_accepted = d.gate.accepted();
  s.commands_rejected = d.gate.rejected();
  if (d.recorder) {
    d.flush_recorder();
    s.frames_recorded = d.recorder->frames();
    s.frames_unrecorded = d.recorder->frames_unrecorded();
  }
  if (d.opt.summary_json) write_summary(s, *d.opt.summary_json);
  return s;
}

void write_summary(const DaemonSummary& s, const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path);
  out << "{\n"
      << "  \"nodes_configured\": " << s.nodes_configured << ",\n"
      << "  \"nodes_operational\": " << s.nodes_operational << ",\n"
      << "  \"frames_rx\": " << s.frames_rx << ",\n"
      << "  \"frames_tx\": " << s.frames_tx << ",\n"
      << "  \"frames_lost\": " << s.frames_lost << ",\n"
      << "  \"frames_recorded\": " << s.frames_recorded << ",\n"
      << "  \"frames_unrecorded\": " << s.frames_unrecorded << ",\n"
      << "  \"latency_us_median\": " << s.latency_us_median << ",\n"
      << "  \"latency_us_p99\": " << s.latency_us_p99 << ",\n"
      << "  \"duration_s\": " << s.duration_s << ",\n"
      << "  \"cpu_share\": " << s.cpu_share << ",\n"
      << "  \"joint_states\": " << s.joint_states << ",\n"
      << "  \"imu_samples\": " << s.imu_samples << ",\n"
      << "  \"foot_contacts\": " << s.foot_contacts << ",\n"
      << "  \"sole_estimates\": " << s.sole_estimates << ",\n"
      << "  \"walking_plans\": " << s.walking_plans << ",\n"
      << "  \"impact_plans\": " << s.impact_plans << ",\n"
      << "  \"health_samples\": " << s.health_samples << ",\n"
      << "  \"commands_accepted\": " << s.commands_accepted << ",\n"
      << "  \"commands_rejected\": " << s.commands_rejected << ",\n"
      << "  \"node_losses\": " << s.node_losses << ",\n"
      << "  \"node_reboots\": " << s.node_reboots << ",\n"
      << "  \"e2e_crc_errors\": " << s.e2e_crc_errors << ",\n"
      << "  \"e2e_repeated\": " << s.e2e_repeated << ",\n"
      << "  \"e2e_wrong_sequence\": " << s.e2e_wrong_sequence << ",\n"
      << "  \"locomotion_steps\": " << s.locomotion_steps << ",\n"
      << "  \"locomotion_deadline_misses\": " << s.locomotion_deadline_misses << ",\n"
      << "  \"locomotion_step_us_max\": " << s.locomotion_step_us_max << ",\n"
      << "  \"locomotion_targets_clamped\": " << s.locomotion_targets_clamped << ",\n"
      << "  \"locomotion_fields_clamped\": " << s.locomotion_fields_clamped << ",\n"
      << "  \"trunk_imu_frames\": " << s.trunk_imu_frames << ",\n"
      << "  \"trunk_imu_refused\": " << s.trunk_imu_refused << ",\n"
      << "  \"locomotion_phase\": \"" << s.locomotion_phase << "\",\n"
      << "  \"locomotion_safe_reason\": \"" << s.locomotion_safe_reason << "\",\n"
      << "  \"ticks\": " << s.ticks << ",\n"
      << "  \"ticks_skipped\": " << s.ticks_skipped << ",\n"
      << "  \"loop_wakes\": " << s.loop_wakes << ",\n"
      << "  \"longest_tick_gap_ms\": " << s.longest_tick_gap_ms << ",\n"
      << "  \"long_tick_gaps\": " << s.long_tick_gaps << ",\n"
      << "  \"heap_kb_1min\": " << s.heap_kb_1min << ",\n"
      << "  \"heap_kb_end\": " << s.heap_kb_end << "\n"
      << "}\n";
}

}  // namespace plantar::plantard
