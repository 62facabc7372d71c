// Experiment joint-tracking's current-loop figures: the firmware's current loop (with its
// measurement path) on the simulated joint with the rotor locked; a q-axis step and a sweep.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "joint_closed_loop.hpp"
#include "plantar/motor_driver/current_loop.hpp"
#include "plantar/motor_driver/measurements.hpp"

namespace plantar::test::joint_tracking {

inline constexpr double kCurrentLoopPi = 3.14159265358979323846;

// The firmware's current loop (with its measurement path) on the plant with the rotor locked.
class LockedRotorCurrentLoop {
 public:
  explicit LockedRotorCurrentLoop(const motor_driver::MotorDriverConfig& config)
      : board_(ClosedLoop::default_plant(), {}), measure_(config), loop_(config) {
    board_.plant().set_rotor_locked(true);
    board_.set_update_handler([](void* self) { static_cast<LockedRotorCurrentLoop*>(self)->isr(); },
                              this);
  }
  void set_iq_ref(double iq_A) { iq_ref_ = static_cast<float>(iq_A); }
  void run_periods(long n) { board_.run_periods(n); }
  double time_s() const { return board_.time_s(); }
  double iq_A() { return board_.plant().state().i_q_A; }

 private:
  void isr() {
    hw::MotorSensorSample sample{};
    board_.read(sample);
    sample.motor_encoder_valid = board_.motor_encoder().read(sample.motor_encoder_counts);
    sample.output_encoder_valid = board_.output_encoder().read(sample.output_encoder_counts);
    if (!measure_.initialised()) {
      measure_.initialise(sample);
    }
    const auto m = measure_.process(sample);
    const auto out = loop_.step({{m.current_A[0], m.current_A[1], m.current_A[2]},
                                 m.bus_V,
                                 m.electrical_angle_rad,
                                 m.electrical_speed_rad_s,
                                 0.0f,
                                 iq_ref_});
    board_.apply({{out.duty[0], out.duty[1], out.duty[2]}, true});
  }

  hw::sim::SimMotorBoard board_;
  motor_driver::MeasurementProcessor measure_;
  motor_driver::CurrentLoop loop_;
  float iq_ref_ = 0.0f;
};

// Closed-loop gain |i_q / i_q,ref| at f_Hz from a 1 A sine, by projection over whole cycles.
inline double current_loop_gain(double f_Hz) {
  LockedRotorCurrentLoop loop(motor_driver::kDefaultConfig);
  const double w = 2 * kCurrentLoopPi * f_Hz;
  const double amplitude_A = 2.0;
  const int settle_cycles = 5, measure_cycles = 10;
  double s = 0, c = 0;
  const double t0 = loop.time_s();
  const double t_end = t0 + (settle_cycles + measure_cycles) / f_Hz;
  while (loop.time_s() < t_end) {
    const double t = loop.time_s() - t0;
    loop.set_iq_ref(amplitude_A * std::sin(w * t));
    loop.run_periods(1);
    const double tm = loop.time_s() - t0;
    if (tm > settle_cycles / f_Hz) {
      s += loop.iq_A() * std::sin(w * tm);
      c += loop.iq_A() * std::cos(w * tm);
    }
  }
  const double n =
      (measure_cycles / f_Hz) / (1.0 / motor_driver::kDefaultConfig.pwm_frequency_Hz);
  return 2.0 * std::hypot(s, c) / n / amplitude_A;
}

// A 0 -> 5 A q-axis step (overshoot) and a frequency sweep (the -3 dB bandwidth).
inline nlohmann::json current_loop_response(const std::filesystem::path& out_dir) {
  LockedRotorCurrentLoop loop(motor_driver::kDefaultConfig);
  loop.run_periods(20);
  const double step_A = 5.0;
  loop.set_iq_ref(step_A);
  const double t0 = loop.time_s();
  std::ofstream csv(out_dir / "current_step.csv");
  csv << "t_s,iq_ref_A,iq_A\n";
  double peak = 0;
  for (int k = 0; k < 200; ++k) {  // 10 ms
    loop.run_periods(1);
    csv << loop.time_s() - t0 << ',' << step_A << ',' << loop.iq_A() << '\n';
    peak = std::max(peak, loop.iq_A());
  }
  double bandwidth = 0;
  nlohmann::json sweep = nlohmann::json::array();
  for (double f = 100; f <= 4000; f *= 1.05) {
    const double g = current_loop_gain(f);
    sweep.push_back({{"f_Hz", f}, {"gain", g}});
    if (bandwidth == 0 && g < 1.0 / std::sqrt(2.0)) {
      bandwidth = f;
      break;
    }
  }
  return {{"bandwidth_hz", bandwidth},
          {"overshoot_pct", std::max(0.0, (peak - step_A) / step_A * 100.0)},
          {"step_A", step_A},
          {"sweep", sweep}};
}

}  // namespace plantar::test::joint_tracking
