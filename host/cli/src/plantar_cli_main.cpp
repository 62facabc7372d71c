// plantar-cli: for people on the robot, over DDS to plantard (`./plantar nodes`, ...).
//
//   plantar-cli nodes [--wait S]                       node list and status
//   plantar-cli enable|disable|quick-stop|fault-reset [--bus B] [--node N]
//   plantar-cli move JOINT=RAD[,JOINT=RAD...] [--time S]   ramp there, wait until reached
//   plantar-cli watch [--duration S]                   live rates and joint positions
//   plantar-cli feet [--foot left|right] [--duration S] [--imus yes]
//                                                      live contact forces (and IMU pitch)
//   plantar-cli record --duration S --csv FILE         joint states to CSV
//   plantar-cli wait-operational [--count N] [--timeout S]
//   plantar-cli param get BUS NODE INDEX[.SUB]                a node's parameter
//   plantar-cli param set BUS NODE INDEX[.SUB] VALUE --type u32|i32|f32|bool
// Each subcommand takes --help. Exit codes: 0 done, 1 not reached / timed out, 2 bad usage.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "plantar/cli/robot_client.hpp"

namespace {

using plantar::cli::RobotClient;

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  double number(const std::string& key, double fallback) const {
    const auto it = options.find(key);
    if (it == options.end()) return fallback;
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (*end != '\0') {
      std::cerr << "plantar-cli: --" << key << ": not a number: " << it->second << "\n";
      std::exit(2);
    }
    return v;
  }
  std::string text(const std::string& key, const std::string& fallback = "") const {
    const auto it = options.find(key);
    return it == options.end() ? fallback : it->second;
  }
};

const std::map<std::string, std::string> kHelp = {
    {"nodes", "plantar-cli nodes [--wait S]: every node plantard supervises, with its state"},
    {"enable", "plantar-cli enable [--bus B] [--node N]: enable motor drivers (all by default)"},
    {"disable", "plantar-cli disable [--bus B] [--node N]"},
    {"quick-stop", "plantar-cli quick-stop [--bus B] [--node N]"},
    {"fault-reset", "plantar-cli fault-reset [--bus B] [--node N]"},
    {"move",
     "plantar-cli move JOINT=RAD[,JOINT=RAD...] [--time S]: ramp the joints there in S s (default "
     "2)"},
    {"watch", "plantar-cli watch [--duration S]: rates and joint positions, once a second"},
    {"feet",
     "plantar-cli feet [--foot left|right] [--duration S] [--imus yes]: each foot's SoftFoot "
     "estimate twice a second (load, tendon, centre of pressure, a bar per pad; --imus: every "
     "IMU's pitch in degrees); until Ctrl-C or S seconds"},
    {"record",
     "plantar-cli record --duration S --csv FILE: joint states (time, position per joint)"},
    {"wait-operational", "plantar-cli wait-operational [--count N] [--timeout S]"},
    {"param",
     "plantar-cli param get BUS NODE INDEX[.SUB] | param set BUS NODE INDEX[.SUB] VALUE --type "
     "u32|i32|f32|bool: a node's parameter (indices: firmware/motor_driver/PARAMETERS.md; "
     "INDEX in hex with 0x or decimal)"},
};

[[noreturn]] void usage(const std::string& error) {
  if (!error.empty()) std::cerr << "plantar-cli: " << error << "\n";
  std::cerr << "usage:\n";
  for (const auto& [cmd, text] : kHelp) std::cerr << "  " << text << "\n";
  std::exit(2);
}

Args parse(int argc, char** argv) {
  if (argc < 2) usage("no subcommand");
  Args a;
  a.command = argv[1];
  if (!kHelp.count(a.command)) usage("unknown subcommand '" + a.command + "'");
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      std::cout << kHelp.at(a.command) << "\n";
      std::exit(0);
    }
    if (s.rfind("--", 0) == 0) {
      if (i + 1 >= argc) usage(s + " needs a value");
      a.options[s.substr(2)] = argv[++i];
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

const char* drive_name(int s) {
  static const char* const names[] = {
      "not ready",         "switch-on disabled", "ready",          "switched on",
      "operation enabled", "quick stop",         "fault reaction", "fault"};
  return s >= 0 && s < 8 ? names[s] : "-";
}

int nodes(RobotClient& c, const Args& a) {
  c.wait([] { return false; }, a.number("wait", 1.0));
  std::printf("%-10s %4s %-12s %-5s %-8s %-20s %5s  %s\n", "bus", "node", "type", "alive",
              "firmware", "drive", "fault", "alarm");
  for (const auto& [key, n] : c.nodes()) {
    std::printf("%-10s %4d %-12s %-5s %-8s %-20s %5u  %s\n", n.bus.c_str(), n.node_id,
                n.node_type == 1 ? "motor_driver" : "imu_board", n.alive ? "yes" : "NO",
                n.firmware_version.c_str(), n.node_type == 1 ? drive_name(n.drive_state) : "-",
                n.fault_code, n.alarm.c_str());
  }
  return c.nodes().empty() ? 1 : 0;
}

// "heel      3.12 N ########" : one bar character per 0.25 N, at most 40.
std::string pad_bar(const std::string& name, double force_N) {
  char head[40];
  std::snprintf(head, sizeof head, "    %-11s %7.3f N ", name.c_str(), force_N);
  const int n = std::clamp(static_cast<int>(std::lround(force_N / 0.25)), 0, 40);
  return head + std::string(static_cast<std::size_t>(n), '#');
}

// The pitch of an IMU's x axis above the horizontal, degrees (the SoftFoot's sagittal angle
// plus the mounting; heading-free).
double pitch_deg(const plantar::cli::ImuView& q) {
  const double x_z = 2.0 * (q.x * q.z - q.w * q.y);  // z component of the rotated x axis
  return std::asin(std::clamp(x_z, -1.0, 1.0)) * 180.0 / M_PI;
}

void print_foot(const RobotClient& c, const std::string& foot, bool imus) {
  const plantar::cli::FootContactView* e = c.latest_contact(foot);
  if (e == nullptr) {
    std::printf("%s foot: no estimate yet\n", foot.c_str());
    return;
  }
  std::printf("%s foot: %s  load %.3f N  tendon %.3f N  CoP x %.1f mm  age %.2f s\n", foot.c_str(),
              e->valid ? "valid" : ("NOT VALID (" + e->reason + ")").c_str(), e->load_N,
              e->tendon_N, 1e3 * e->cop_x_m, e->age_s);
  for (std::size_t k = 0; k < e->body.size() && k < e->force_N.size(); ++k) {
    std::printf("%s%s\n", pad_bar(e->body[k], e->force_N[k]).c_str(),
                static_cast<int>(k) == e->contact_body ? "  <- main contact" : "");
  }
  if (!imus) return;
  std::printf("    IMU pitch [deg]:");
  for (int k = 0; k < 13; ++k) {
    const auto it = c.imus().find({foot, k});
    if (it == c.imus().end()) {
      std::printf("    -  ");
    } else {
      std::printf(" %6.2f", pitch_deg(it->second));
    }
  }
  std::printf("\n");
}

int feet(RobotClient& c, const Args& a) {
  const std::string only = a.text("foot");
  if (!only.empty() && only != "left" && only != "right") usage("feet: --foot left|right");
  const bool imus = a.text("imus") == "yes";
  std::vector<std::string> which;
  for (const char* f : {"left", "right"}) {
    if (only.empty() || only == f) which.emplace_back(f);
  }
  for (const std::string& f : which) {
    c.watch_foot(f);
    if (imus) c.watch_imus(f);
  }
  const double duration_s = a.number("duration", 0);
  const auto start = std::chrono::steady_clock::now();
  while (duration_s <= 0 ||
         std::chrono::steady_clock::now() - start < std::chrono::duration<double>(duration_s)) {
    c.wait([] { return false; }, 0.5);
    for (const std::string& f : which) print_foot(c, f, imus);
    std::printf("\n");
    std::fflush(stdout);
  }
  return c.foot_contacts().empty() ? 1 : 0;
}

// Until 2026-12-23 this waited a fixed 0.5 s for discovery and exited 0 whatever happened: a
// request written before plantard's reader matched was lost without a word.
int request(RobotClient& c, const Args& a, int command) {
  constexpr double kSeconds = 5.0;
  if (c.request(a.text("bus"), static_cast<int>(a.number("node", 0)), command, kSeconds)) return 0;
  std::fprintf(stderr,
               "plantar-cli: no plantard acknowledged the request within %.0f s (is it running, "
               "with this DDS configuration?)\n",
               kSeconds);
  return 1;
}

int move(RobotClient& c, const Args& a) {
  if (a.positional.size() != 1) usage("move: JOINT=RAD[,JOINT=RAD...]");
  std::vector<std::string> joints;
  std::vector<double> targets;
  std::stringstream list(a.positional[0]);
  for (std::string item; std::getline(list, item, ',');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) usage("move: '" + item + "' is not JOINT=RAD");
    joints.push_back(item.substr(0, eq));
    targets.push_back(std::atof(item.substr(eq + 1).c_str()));
  }
  if (!c.wait(
          [&] {
            for (const auto& j : joints)
              if (std::isnan(c.position(j))) return false;
            return true;
          },
          5)) {
    std::cerr << "plantar-cli: no joint state for " << a.positional[0] << "\n";
    return 1;
  }
  std::vector<double> start;
  for (const auto& j : joints) start.push_back(c.position(j));
  const double T = std::max(0.05, a.number("time", 2.0));
  const auto t0 = std::chrono::steady_clock::now();
  bool reached = false;
  while (!reached) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double s = std::min(1.0, t / T);
    std::vector<double> p;
    for (std::size_t k = 0; k < joints.size(); ++k)
      p.push_back(start[k] + (targets[k] - start[k]) * s);
    c.command(joints, p);
    c.wait([] { return false; }, 0.01);
    reached = s >= 1.0;
    for (std::size_t k = 0; k < joints.size() && reached; ++k)
      reached = std::fabs(c.position(joints[k]) - targets[k]) < 0.01;
    if (t > T + 5) break;
    for (const auto& r : c.rejections()) std::cerr << "plantar-cli: rejected: " << r << "\n";
    c.rejections().clear();
  }
  for (std::size_t k = 0; k < joints.size(); ++k) {
    std::printf("%s: %.4f rad (target %.4f)\n", joints[k].c_str(), c.position(joints[k]),
                targets[k]);
  }
  return reached ? 0 : 1;
}

int watch(RobotClient& c, const Args& a) {
  const double duration = a.number("duration", 0);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t last_js = 0, last_h = 0;
  for (int second = 1;; ++second) {
    c.wait([] { return false; }, 1.0);
    const std::uint64_t js = c.samples("joint_states"), h = c.samples("health");
    std::printf("t=%3ds joint_states %5llu/s health %3llu/s nodes operational %d/%zu |", second,
                static_cast<unsigned long long>(js - last_js),
                static_cast<unsigned long long>(h - last_h), c.operational(), c.nodes().size());
    for (const auto& j : c.joint_names()) std::printf(" %s %+.3f", j.c_str(), c.position(j));
    std::printf("\n");
    std::fflush(stdout);
    last_js = js;
    last_h = h;
    c.joint_states().clear();
    if (duration > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= duration)
      return 0;
  }
}

int record(RobotClient& c, const Args& a) {
  const std::string path = a.text("csv");
  if (path.empty()) usage("record: --csv FILE is required");
  c.set_joint_state_history(std::numeric_limits<std::size_t>::max());  // --duration bounds it
  c.wait([] { return false; }, a.number("duration", 5));
  std::ofstream out(path);
  out << "t_s";
  for (const auto& j : c.joint_names()) out << "," << j;
  out << "\n";
  const auto& s = c.joint_states();
  for (const auto& x : s) {
    out << static_cast<double>(x.stamp_ns - s.front().stamp_ns) * 1e-9;
    for (double p : x.position_rad) out << "," << p;
    out << "\n";
  }
  std::printf("%s: %zu joint states\n", path.c_str(), s.size());
  return s.empty() ? 1 : 0;
}

// "0x2204.1" -> {0x2204, 1}; exits with usage on anything else.
std::pair<int, int> parse_index(const std::string& text) {
  const auto dot = text.find('.');
  char* end = nullptr;
  const long index = std::strtol(text.substr(0, dot).c_str(), &end, 0);
  long sub = 0;
  bool ok = *end == '\0' && index >= 0 && index <= 0xFFFF && !text.empty();
  if (dot != std::string::npos) {
    sub = std::strtol(text.c_str() + dot + 1, &end, 0);
    ok = ok && *end == '\0' && sub >= 0 && sub <= 255;
  }
  if (!ok) usage("param: '" + text + "' is not INDEX[.SUB] (0..0xFFFF, 0..255)");
  return {static_cast<int>(index), static_cast<int>(sub)};
}

std::string format_value(int type, std::uint32_t raw) {
  char text[48];
  if (type == 2) {
    float f = 0;
    std::memcpy(&f, &raw, sizeof f);
    std::snprintf(text, sizeof text, "%.9g (f32)", static_cast<double>(f));
  } else if (type == 1) {
    std::snprintf(text, sizeof text, "%d (i32)", static_cast<std::int32_t>(raw));
  } else if (type == 3) {
    std::snprintf(text, sizeof text, "%s (bool)", raw != 0 ? "true" : "false");
  } else {
    std::snprintf(text, sizeof text, "%u (u32)", raw);
  }
  return text;
}

// VALUE as the bits of `type`; exits with usage when it does not parse or fit.
std::pair<int, std::uint32_t> parse_value(const std::string& type, const std::string& text) {
  char* end = nullptr;
  if (type == "f32") {
    const float f = std::strtof(text.c_str(), &end);
    if (*end != '\0' || text.empty() || !std::isfinite(f))
      usage("param: not a finite f32: " + text);
    std::uint32_t raw = 0;
    std::memcpy(&raw, &f, sizeof raw);
    return {2, raw};
  }
  if (type == "bool") {
    if (text != "true" && text != "false") usage("param: bool is true or false");
    return {3, text == "true" ? 1U : 0U};
  }
  const long long v = std::strtoll(text.c_str(), &end, 0);
  const bool fits =
      type == "u32" ? (v >= 0 && v <= 0xFFFFFFFFLL) : (v >= INT32_MIN && v <= INT32_MAX);
  if (*end != '\0' || text.empty() || !fits || (type != "u32" && type != "i32")) {
    usage("param: --type u32|i32|f32|bool and a value of that type");
  }
  return {type == "u32" ? 0 : 1, static_cast<std::uint32_t>(v)};
}

int param(RobotClient& c, const Args& a) {
  const auto& p = a.positional;
  const bool set = !p.empty() && p[0] == "set";
  if (p.empty() || (p[0] != "get" && !set) || p.size() != (set ? 5U : 4U)) {
    usage("param get BUS NODE INDEX[.SUB] | param set BUS NODE INDEX[.SUB] VALUE --type T");
  }
  const auto [index, sub] = parse_index(p[3]);
  const auto [type, raw] =
      set ? parse_value(a.text("type"), p[4]) : std::pair<int, std::uint32_t>{0, 0};
  c.wait([] { return false; }, 0.5);  // discovery
  const auto answer = c.param(p[1], std::atoi(p[2].c_str()), index, sub, set, type, raw, 3.0);
  if (!answer) {
    std::printf("no answer from plantard\n");
    return 1;
  }
  std::printf(
      "%s node %s 0x%04X.%d: %s%s%s\n", p[1].c_str(), p[2].c_str(), index, sub,
      answer->reason.c_str(), answer->result == 0 ? " = " : "",
      answer->result == 0 ? format_value(answer->value_type, answer->value_raw).c_str() : "");
  return answer->result == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  try {
    RobotClient c;
    if (a.command == "nodes") return nodes(c, a);
    if (a.command == "enable") return request(c, a, 1);
    if (a.command == "disable") return request(c, a, 2);
    if (a.command == "quick-stop") return request(c, a, 3);
    if (a.command == "fault-reset") return request(c, a, 4);
    if (a.command == "move") return move(c, a);
    if (a.command == "watch") return watch(c, a);
    if (a.command == "record") return record(c, a);
    if (a.command == "feet") return feet(c, a);
    if (a.command == "param") return param(c, a);
    if (a.command == "wait-operational") {
      const int count = static_cast<int>(a.number("count", 1));
      const bool ok = c.wait([&] { return c.operational() >= count; }, a.number("timeout", 30));
      std::printf("%d nodes operational\n", c.operational());
      return ok ? 0 : 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "plantar-cli: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
