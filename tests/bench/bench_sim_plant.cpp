// Cost of one PWM period of the CVODE joint plant (the closed-loop simulation's budget).
#include <benchmark/benchmark.h>

#include <cmath>

#include "joint_closed_loop.hpp"
#include "plantar/sim/pmsm_joint_plant.hpp"

namespace {

void BM_PlantAdvanceOnePwmPeriod(benchmark::State& state) {
  auto params = plantar::sim::load_pmsm_joint_params(plantar::sim::default_joint_config_path());
  params.solver.method = static_cast<plantar::sim::IntegrationMethod>(state.range(0));
  plantar::sim::PmsmJointPlant plant(params, plantar::sim::PmsmJointState{});
  const double period_s = 1.0 / params.inverter.pwm_frequency_Hz;
  int k = 0;
  for (auto _ : state) {
    // Duties change every period, as under closed-loop control.
    const double theta = plant.electrical_angle_rad();
    const double v_alpha = -2.0 * std::sin(theta) / params.inverter.bus_voltage_V;
    const double v_beta = 2.0 * std::cos(theta) / params.inverter.bus_voltage_V;
    plant.set_duties({0.5 + v_alpha, 0.5 - 0.5 * v_alpha + 0.866 * v_beta,
                      0.5 - 0.5 * v_alpha - 0.866 * v_beta});
    plant.advance(period_s);
    ++k;
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(period_s * static_cast<double>(k), benchmark::Counter::kIsRate);
}
// Arg 0: cvode-bdf, 1: arkode-erk (compared in the same run).
BENCHMARK(BM_PlantAdvanceOnePwmPeriod)
    ->Arg(static_cast<int>(plantar::sim::IntegrationMethod::kCvodeBdf))
    ->Arg(static_cast<int>(plantar::sim::IntegrationMethod::kArkodeErk));

}  // namespace

// The closed-loop simulation: motor-driver firmware + sim board + plant, one simulated second
// of a 20 deg, 0.5 Hz sine per iteration. real_time_factor = simulated s / wall s.
void BM_ClosedLoopJointSimulatedSecond(benchmark::State& state) {
  plantar::test::ClosedLoop loop;
  loop.run(0.001);
  loop.driver.control(plantar::motor_driver::NodeControl::kEnable);
  const double w = 2 * 3.14159265358979323846 * 0.5;
  const double amplitude = 20 * 3.14159265358979323846 / 180;
  for (auto _ : state) {
    loop.run(1.0, [&](double t) {
      return plantar::motor_driver::JointReference{
          static_cast<float>(amplitude * std::sin(w * t)),
          static_cast<float>(amplitude * w * std::cos(w * t)), 0.0f};
    });
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopJointSimulatedSecond)->Unit(benchmark::kMillisecond);
