// `./plantar demo` until the daemon issue makes it the whole robot: the motor-driver firmware
// (U-K joint loop, FOC current loop) drives the simulated M107-class joint through a short
// programme - hold, 30 deg move, 20 deg 0.5 Hz sine, return - printing progress and a summary,
// and writing out/demo/{demo.csv,summary.json,demo.png}.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "experiment_args.hpp"
#include "joint_closed_loop.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDuration_s = 8.0;

// The programme: target position and velocity at time t.
plantar::motor_driver::JointReference programme(double t) {
  double q = 0, v = 0;
  if (t < 0.5) {
    q = 0;
  } else if (t < 2.0) {
    q = 30 * kDeg;
  } else if (t < 6.0) {
    const double w = 2 * kPi * 0.5;
    q = 30 * kDeg + 20 * kDeg * std::sin(w * (t - 2.0));
    v = 20 * kDeg * w * std::cos(w * (t - 2.0));
  } else {
    q = 0;
  }
  return {static_cast<float>(q), static_cast<float>(v), 0.0f};
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = plantar::test::parse_experiment_args(argc, argv);
  std::filesystem::create_directories(args.out_dir);
  plantar::test::ClosedLoop loop;
  loop.run(0.001);
  if (loop.driver.control(plantar::motor_driver::NodeControl::kEnable) !=
      plantar::motor_driver::ControlResult::kAccepted) {
    std::cerr << "demo: the drive refused to enable\n";
    return 1;
  }
  std::ofstream csv(args.out_dir / "demo.csv");
  csv << "t_s,target_deg,q_deg,torque_Nm,iq_A,winding_C\n";
  double next_sample = 0, next_progress = 1.0, sum2 = 0, max_abs_iq = 0;
  long n = 0;
  const auto wall_start = std::chrono::steady_clock::now();
  loop.run(kDuration_s, programme, [&](double t) {
    const auto s = loop.driver.status();
    const double q = loop.board.plant().output_angle_rad();
    max_abs_iq = std::max(max_abs_iq, std::abs(loop.board.plant().state().i_q_A));
    if (t >= next_sample) {
      const double target = programme(t).position_rad;
      csv << t << ',' << target / kDeg << ',' << q / kDeg << ',' << s.torque_Nm << ',' << s.iq_A
          << ',' << loop.board.plant().state().winding_C << '\n';
      if (t > 2.5 && t < 6.0) {  // sine segment, after its start
        sum2 += (q - target) * (q - target);
        ++n;
      }
      next_sample += 0.002;
    }
    if (t >= next_progress) {
      std::printf("[demo] t = %.0f / %.0f s  q = %7.3f deg  state: %s\n", t, kDuration_s, q / kDeg,
                  plantar::motor_driver::drive_state_name(s.state));
      std::fflush(stdout);
      next_progress += 1.0;
    }
  });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const auto s = loop.driver.status();
  nlohmann::json summary = {
      {"simulated_s", kDuration_s},
      {"wall_s", wall_s},
      {"real_time_factor", kDuration_s / wall_s},
      {"sine_rmse_deg", std::sqrt(sum2 / std::max(1L, n)) / kDeg},
      {"final_error_deg", (loop.board.plant().output_angle_rad() - 0.0) / kDeg},
      {"max_abs_iq_A", max_abs_iq},
      {"winding_C", loop.board.plant().state().winding_C},
      {"state", plantar::motor_driver::drive_state_name(s.state)},
      {"latched_faults", s.latched_faults}};
  std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
  std::printf(
      "[demo] summary: sine RMSE %.4f deg, max |i_q| %.2f A, winding %.2f C, %s, "
      "%.1f x real time\n",
      summary["sine_rmse_deg"].get<double>(), max_abs_iq, summary["winding_C"].get<double>(),
      plantar::motor_driver::drive_state_name(s.state), summary["real_time_factor"].get<double>());
  plantar::test::plot(args, "plot_joint_demo.py");
  std::printf("[demo] wrote %s/{demo.csv,summary.json,demo.png}\n", args.out_dir.c_str());
  return s.latched_faults == 0u ? 0 : 1;
}
