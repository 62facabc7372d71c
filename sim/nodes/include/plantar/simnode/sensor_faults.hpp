// The simulated boards' sensor faults (issue 12), scheduled on the board's simulated clock:
// seconds since the process started its boards. The boards are paced to real time, so this is
// wall time since start, less the boards' start-up and any stall not yet caught up (a board never
// runs ahead of the wall clock). The boards apply them through the hooks the in-process tests
// use (tests/faults/test_faults_in_process.cpp):
//   plantar-sim-motor --fault-encoder-at S[:DURATION]  the motor encoder stops answering
//                                                     (JointSensorModel::faults()
//                                                     .motor_encoder_disconnected) from S for
//                                                     DURATION s, or for ever
//   plantar-sim-motor --fault-vbus T:V[,T:V...]       the bus voltage (SimMotorBoard::
//                                                     set_bus_voltage), piecewise constant;
//                                                     the board's nominal before the first T
//   plantar-sim-imu   --fault-imu BOARD:IMU:MODE@S[:DURATION][,...]
//                                                     IMU k of board BOARD (33, 34) fails
//                                                     (Mpu9250Model::set_fault), MODE absent |
//                                                     stuck | saturated | wrong-chip
// Bad values throw std::invalid_argument with a message (the programs exit 2 before opening a
// bus).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "plantar/sim/mpu9250_model.hpp"

namespace plantar::simnode {

// [at_s, at_s + duration_s); for ever when duration_s < 0.
struct FaultWindow {
  double at_s = 0;
  double duration_s = -1;
  bool active(double t_s) const {
    return t_s >= at_s && (duration_s < 0 || t_s < at_s + duration_s);
  }
};

// "S" (for ever) or "S:DURATION", S >= 0, DURATION > 0 (seconds).
FaultWindow parse_fault_window(const std::string& option, const std::string& text);

struct VoltageStep {
  double t_s = 0;
  double bus_V = 0;
};

// "T:V,T:V,...": times >= 0 strictly increasing, voltages 0..100 V.
std::vector<VoltageStep> parse_voltage_profile(const std::string& option, const std::string& text);
// The profile's voltage at t_s; none before its first step (the board keeps its own).
std::optional<double> voltage_at(const std::vector<VoltageStep>& profile, double t_s);

// plantar-sim-motor's sensor faults, applied to every board of the process.
struct MotorSensorFaults {
  std::vector<FaultWindow> encoder;      // motor encoder disconnected (the option repeats)
  std::vector<VoltageStep> bus_voltage;  // empty: the board's nominal throughout
  // Takes `option` (with `value`) if it is one of the above; throws std::invalid_argument.
  bool parse(const std::string& option, const std::string& value);
  bool encoder_disconnected(double t_s) const;
  bool any() const { return !encoder.empty() || !bus_voltage.empty(); }
};

struct ImuFaultSpec {
  int board = 0;  // node id
  int imu = 0;    // 0..12
  sim::ImuFault mode = sim::ImuFault::kNone;
  FaultWindow window;
};

// "BOARD:IMU:MODE@S[:DURATION]" items, comma-separated. BOARD 33 or 34, IMU 0..12.
std::vector<ImuFaultSpec> parse_imu_faults(const std::string& option, const std::string& text);
// The fault IMU `imu` of board `board` has at t_s: the last listed spec active then, else kNone;
// none if no spec names that IMU (it is left alone).
std::optional<sim::ImuFault> imu_fault_at(const std::vector<ImuFaultSpec>& specs, int board,
                                          int imu, double t_s);
const char* imu_fault_name(sim::ImuFault fault);

// Help text of the options above.
inline constexpr const char* kMotorSensorFaultOptionsHelp =
    "  Sensor faults on every board of this process, on its simulated clock (seconds since\n"
    "  start; paced to the wall clock, behind it by start-up and uncaught stalls):\n"
    "    --fault-encoder-at S[:D]  motor encoder disconnected from S for D s (or for ever);\n"
    "                              repeatable\n"
    "    --fault-vbus T:V[,T:V...] bus voltage V volts from T s on (piecewise constant,\n"
    "                              0..100 V; the nominal before the first T)\n";
inline constexpr const char* kImuFaultOptionsHelp =
    "  --fault-imu BOARD:IMU:MODE@S[:D][,...]  IMU (0..12) of board 33/34 fails from S for D s\n"
    "      (or for ever), on the board's simulated clock (seconds since start); MODE absent |\n"
    "      stuck | saturated | wrong-chip; repeatable\n";

}  // namespace plantar::simnode
