// Real-time factor of the MuJoCo twin in process (issue 24 item 5): the whole robot standing
// under joint control, 10 ms of robot time per iteration.
//   BM_TwinPlantTorque: torque level (TwinPlant, a joint PD in the loop, no drives).
//   BM_TwinRobot/<fidelity>/<timestep_us>: firmware in the loop, 8 motor drivers (the real
//     firmware: current loop 20 kHz, PID joint loop 2 kHz, CAN node at 10 kHz polls; feedback
//     frames on the robot's internal bus, drained), fidelity 0 = PMSM plants on SUNDIALS,
//     1 = ideal current loop; MuJoCo at timestep_us.
// real_time_factor = robot seconds per wall second (> 1: faster than real time). Repetitions
// give the median and p99 of the iteration time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "plantar/sim/twin/twin_robot.hpp"

namespace tw = plantar::sim::twin;
namespace md = plantar::motor_driver;

namespace {

constexpr double kIteration_s = 0.01;

double p99(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[static_cast<std::size_t>(0.99 * static_cast<double>(s.size() - 1))];
}

void BM_TwinPlantTorque(benchmark::State& state) {
  tw::TwinPlant plant(tw::load_twin_config(tw::default_twin_config_path()));
  plant.reset_standing(0.6);
  const tw::JointArray q_ref = plant.truth().q_rad;
  const int steps = static_cast<int>(std::lround(kIteration_s / plant.timestep_s()));
  double simulated = 0;
  for (auto _ : state) {
    for (int k = 0; k < steps; ++k) {
      const tw::TwinTruth& t = plant.truth();
      tw::JointArray tau{};
      for (std::size_t i = 0; i < tw::kJoints; ++i) {
        tau[i] = 2000.0 * (q_ref[i] - t.q_rad[i]) - 100.0 * t.qd_radps[i];
      }
      plant.set_joint_torques_Nm(tau);
      plant.step();
    }
    simulated += kIteration_s;
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TwinPlantTorque)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("p99", p99);

void BM_TwinRobot(benchmark::State& state) {
  tw::TwinRobotConfig c = tw::default_twin_robot_config();
  c.fidelity =
      state.range(0) == 0 ? tw::DriveFidelity::kFirmwarePmsm : tw::DriveFidelity::kIdealCurrent;
  c.plant.timestep_s = static_cast<double>(state.range(1)) * 1e-6;
  c.drive.controller = md::JointController::kPid;
  tw::TwinRobot robot(c);
  plantar::hw::sim::SimCanEndpoint& host = robot.internal_bus().attach();
  robot.reset_standing(0.6);
  robot.step_period_1ms();
  robot.enable_all();
  std::array<md::JointReference, tw::kJoints> hold{};
  for (int i = 0; i < tw::kJoints; ++i) {
    hold[static_cast<std::size_t>(i)] = {static_cast<float>(tw::drive_from_host(
                                             i, robot.truth().q_rad[static_cast<std::size_t>(i)])),
                                         0, 0};
  }
  double simulated = 0;
  plantar::hw::CanFrame frame{};
  for (auto _ : state) {
    for (int ms = 0; ms < 10; ++ms) {
      robot.command_all(hold);
      robot.step_period_1ms();
      while (host.receive(frame)) {
      }
    }
    simulated += kIteration_s;
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TwinRobot)
    ->ArgNames({"ideal", "timestep_us"})
    ->Args({0, 500})
    ->Args({0, 1000})
    ->Args({0, 50})
    ->Args({1, 500})
    ->Args({1, 1000})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("p99", p99);

}  // namespace
