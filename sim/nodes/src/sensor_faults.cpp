#include "plantar/simnode/sensor_faults.hpp"

#include <cctype>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "plantar/simnode/can_faults.hpp"

namespace plantar::simnode {

namespace {

constexpr double kMaxTimeS = 1e6;
constexpr double kMaxBusV = 100.0;
constexpr int kImusPerBoard = 13;

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, separator)) items.push_back(item);
  if (!text.empty() && text.back() == separator) items.emplace_back();  // "a," has an empty item
  return items;
}

[[noreturn]] void bad(const std::string& option, const std::string& item, const char* want) {
  throw std::invalid_argument(option + ": '" + item + "': want " + want);
}

sim::ImuFault imu_mode(const std::string& option, const std::string& item,
                       const std::string& name) {
  if (name == "absent") return sim::ImuFault::kAbsent;
  if (name == "stuck") return sim::ImuFault::kStuck;
  if (name == "saturated") return sim::ImuFault::kSaturated;
  if (name == "wrong-chip") return sim::ImuFault::kWrongWhoAmI;
  bad(option, item, "MODE absent, stuck, saturated or wrong-chip");
}

// A decimal integer in [lo, hi], all of `text`; -1 otherwise.
int integer(const std::string& text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  const bool whole =
      !text.empty() && *end == '\0' && std::isdigit(static_cast<unsigned char>(text[0]));
  return whole && v >= lo && v <= hi ? static_cast<int>(v) : -1;
}

}  // namespace

FaultWindow parse_fault_window(const std::string& option, const std::string& text) {
  const auto colon = text.find(':');
  FaultWindow w;
  w.at_s = option_number(option, text.substr(0, colon), 0, kMaxTimeS);
  if (colon != std::string::npos) {
    w.duration_s = option_number(option + " (duration)", text.substr(colon + 1), 0, kMaxTimeS);
    if (w.duration_s <= 0) bad(option, text, "a duration > 0 s");
  }
  return w;
}

std::vector<VoltageStep> parse_voltage_profile(const std::string& option, const std::string& text) {
  std::vector<VoltageStep> out;
  for (const std::string& item : split(text, ',')) {
    const auto colon = item.find(':');
    if (colon == std::string::npos) bad(option, item, "T:V (seconds:volts)");
    const VoltageStep step{option_number(option, item.substr(0, colon), 0, kMaxTimeS),
                           option_number(option, item.substr(colon + 1), 0, kMaxBusV)};
    if (!out.empty() && step.t_s <= out.back().t_s) bad(option, item, "times strictly increasing");
    out.push_back(step);
  }
  if (out.empty()) bad(option, text, "at least one T:V");
  return out;
}

std::optional<double> voltage_at(const std::vector<VoltageStep>& profile, double t_s) {
  std::optional<double> v;
  for (const VoltageStep& s : profile) {
    if (s.t_s > t_s) break;
    v = s.bus_V;
  }
  return v;
}

bool MotorSensorFaults::parse(const std::string& option, const std::string& value) {
  if (option == "--fault-encoder-at") {
    encoder.push_back(parse_fault_window(option, value));
    return true;
  }
  if (option == "--fault-vbus") {
    if (!bus_voltage.empty()) bad(option, value, "one profile (the option given once)");
    bus_voltage = parse_voltage_profile(option, value);
    return true;
  }
  return false;
}

bool MotorSensorFaults::encoder_disconnected(double t_s) const {
  for (const FaultWindow& w : encoder) {
    if (w.active(t_s)) return true;
  }
  return false;
}

std::vector<ImuFaultSpec> parse_imu_faults(const std::string& option, const std::string& text) {
  std::vector<ImuFaultSpec> out;
  for (const std::string& item : split(text, ',')) {
    const auto at = item.find('@');
    const std::vector<std::string> what = split(item.substr(0, at), ':');
    if (at == std::string::npos || what.size() != 3) bad(option, item, "BOARD:IMU:MODE@S[:D]");
    ImuFaultSpec s;
    s.board = integer(what[0], 33, 34);
    s.imu = integer(what[1], 0, kImusPerBoard - 1);
    if (s.board < 0 || s.imu < 0) bad(option, item, "BOARD 33 or 34, IMU 0..12 (integers)");
    s.mode = imu_mode(option, item, what[2]);
    s.window = parse_fault_window(option, item.substr(at + 1));
    out.push_back(s);
  }
  if (out.empty()) bad(option, text, "at least one BOARD:IMU:MODE@S[:D]");
  return out;
}

std::optional<sim::ImuFault> imu_fault_at(const std::vector<ImuFaultSpec>& specs, int board,
                                          int imu, double t_s) {
  std::optional<sim::ImuFault> fault;
  for (const ImuFaultSpec& s : specs) {
    if (s.board != board || s.imu != imu) continue;
    if (!fault) fault = sim::ImuFault::kNone;
    if (s.window.active(t_s)) fault = s.mode;
  }
  return fault;
}

const char* imu_fault_name(sim::ImuFault fault) {
  switch (fault) {
    case sim::ImuFault::kNone:
      return "none";
    case sim::ImuFault::kAbsent:
      return "absent";
    case sim::ImuFault::kWrongWhoAmI:
      return "wrong-chip";
    case sim::ImuFault::kStuck:
      return "stuck";
    case sim::ImuFault::kSaturated:
      return "saturated";
  }
  return "unknown";
}

}  // namespace plantar::simnode
