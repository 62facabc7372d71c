// Experiment walking (seed 003 §5.3, issue 10): the biped of config/gait.toml walks 12 steps
// of 0.15 m at 0.3 m/s (step height 0.05 m) in the SUNDIALS walking body under the SRB MPC
// (horizon 1.0 s, re-solved every 1 ms), then again under VMC; then both under the same lateral
// push. Reports the seed's figures (pitch/roll extremes, within +-3 deg in the seed), the COM
// tracking error, the foot forces, and whether each controller recovers from the push.
// Writes out/walking/{summary.json,table.txt,*.csv,*.png}; exits 1 unless the bar holds: the MPC
// walk completes without falling with pitch and roll within the seed's +-3 deg (bar_met).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>

#include "experiment_args.hpp"
#include "gait_config.hpp"
#include "plantar/gait/wpg.hpp"
#include "walking_loop.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kSeedTiltBar_deg = 3.0;
using plantar::LegSide;
using plantar::gait::StanceMode;
using plantar::test::Push;
using plantar::test::WalkRun;

void write_csv(const fs::path& path, const WalkRun& run) {
  std::ofstream f(path);
  f << "t_s,x_m,y_m,z_m,x_ref_m,y_ref_m,z_ref_m,vx_mps,roll_deg,pitch_deg,yaw_deg,"
       "fz_left_N,fz_right_N,fy_left_N,fy_right_N,want_fz_left_N,want_fz_right_N,"
       "want_fy_left_N,want_fy_right_N,stance_left,stance_right,limited,mpc_fallback,"
       "control_us\n";
  const double d = 180.0 / std::numbers::pi;
  for (const auto& s : run.samples) {
    f << s.t_s << ',' << s.com_m.x() << ',' << s.com_m.y() << ',' << s.com_m.z() << ','
      << s.com_ref_m.x() << ',' << s.com_ref_m.y() << ',' << s.com_ref_m.z() << ','
      << s.velocity_mps.x() << ',' << s.roll_rad * d << ',' << s.pitch_rad * d << ','
      << s.yaw_rad * d << ',' << s.force_N[0].z() << ',' << s.force_N[1].z() << ','
      << s.force_N[0].y() << ',' << s.force_N[1].y() << ',' << s.wanted_N[0].z() << ','
      << s.wanted_N[1].z() << ',' << s.wanted_N[0].y() << ',' << s.wanted_N[1].y() << ','
      << s.stance[0] << ',' << s.stance[1] << ',' << (s.limited[0] || s.limited[1]) << ','
      << plantar::gait::is_fallback(s.mpc) << ',' << s.control_us << '\n';
  }
}

nlohmann::json run_json(const WalkRun& r) {
  return {{"fallen", r.fallen},
          {"fall_time_s", r.fall_time_s},
          {"steps", r.touchdowns.size()},
          {"speed_mps", r.speed_mps},
          {"pitch_max_deg", r.pitch_max_deg},
          {"roll_max_deg", r.roll_max_deg},
          {"max_tilt_deg", r.max_tilt_deg},
          {"com_rmse_m", r.com_rmse_m},
          {"mpc_fallback_steps", r.fallbacks},
          {"ground_limited_steps", r.limited_steps},
          {"mean_control_us", r.mean_control_us},
          {"max_control_us", r.max_control_us}};
}

// Peak vertical foot force, and its mean over single support (= the weight if the COM height
// is held).
std::pair<double, double> foot_forces(const WalkRun& run) {
  double peak = 0, sum = 0;
  int n = 0;
  for (const auto& s : run.samples) {
    peak = std::max({peak, s.force_N[0].z(), s.force_N[1].z()});
    if (s.phase == plantar::gait::GaitPhase::kSingleSupport && s.stance[0] != s.stance[1]) {
      sum += s.force_N[0].z() + s.force_N[1].z();
      ++n;
    }
  }
  return {peak, n > 0 ? sum / n : 0.0};
}

void print_table(const fs::path& path, const plantar::test::GaitConfig& c,
                 const nlohmann::json& j) {
  std::ofstream table(path);
  char line[200];
  const auto print = [&](const char* text) {
    std::cout << text << '\n';
    table << text << '\n';
  };
  print("Seed 003 5.3, dynamic walking under the SRB MPC (SUNDIALS walking body)");
  print("Parameter / figure            Paper          Ours");
  std::snprintf(line, sizeof line,
                "Prediction horizon            1.0 s          %.1f s (%d knots of %.0f ms)",
                c.controller.mpc.horizon_s, c.controller.mpc.knots,
                1e3 * c.controller.mpc.horizon_s / c.controller.mpc.knots);
  print(line);
  std::snprintf(line, sizeof line,
                "Control period                1 ms           %.0f ms (MPC re-solved every period)",
                1e3 * c.control_period_s);
  print(line);
  std::snprintf(line, sizeof line, "Step length                   0.15 m         %.2f m",
                c.gait.step_length_m);
  print(line);
  std::snprintf(line, sizeof line, "Step height                   0.05 m         %.2f m",
                c.gait.step_height_m);
  print(line);
  std::snprintf(line, sizeof line, "Cruising speed                0.3 m/s        %.3f m/s",
                j["speed_mps"].get<double>());
  print(line);
  std::snprintf(line, sizeof line, "Steps (touch-downs)           -              %d",
                j["steps"].get<int>());
  print(line);
  std::snprintf(line, sizeof line, "Pitch extreme                 within +-3 deg %.3f deg",
                j["pitch_max_deg"].get<double>());
  print(line);
  std::snprintf(line, sizeof line, "Roll extreme                  within +-3 deg %.3f deg",
                j["roll_max_deg"].get<double>());
  print(line);
  std::snprintf(line, sizeof line, "COM tracking RMSE             -              %.2f mm",
                1e3 * j["com_rmse_m"].get<double>());
  print(line);
  std::snprintf(line, sizeof line,
                "Foot F_z peak / SSP mean      -              %.0f N / %.0f N (weight %.0f N)",
                j["foot_fz_peak_N"].get<double>(), j["foot_fz_mean_single_support_N"].get<double>(),
                j["weight_N"].get<double>());
  print(line);
  print("");
  print(
      "Controller  walk: roll max  pitch max  COM RMSE  ground-limited steps | push: recovered  "
      "max tilt");
  for (const char* name : {"vmc", "mpc"}) {
    const auto& w = j[name];
    const auto& p = j["push"][name];
    std::snprintf(
        line, sizeof line, "%-10s  %9.3f deg %7.3f deg %7.2f mm %10d           | %-9s  %8.2f deg",
        name[0] == 'm' ? "MPC" : "VMC", w["roll_max_deg"].get<double>(),
        w["pitch_max_deg"].get<double>(), 1e3 * w["com_rmse_m"].get<double>(),
        w["ground_limited_steps"].get<int>(), p["recovered"].get<bool>() ? "yes" : "no (fell)",
        p["max_tilt_deg"].get<double>());
    print(line);
  }
  std::snprintf(line, sizeof line,
                "Push: %.0f N lateral (+y) for %.2f s at t = %.2f s (single support): %.1f N s",
                j["push"]["force_N"][1].get<double>(), j["push"]["duration_s"].get<double>(),
                j["push"]["start_s"].get<double>(), j["push"]["impulse_Ns"].get<double>());
  print(line);
}

// Seed 000's WPG on the same plan: F^d, Z^d per foot (the sole estimator's input).
nlohmann::json write_wpg(const fs::path& path, const plantar::test::GaitConfig& c) {
  const plantar::gait::GaitPlan plan(c.gait, c.robot, c.control_period_s);
  const auto t0 = std::chrono::steady_clock::now();
  const plantar::gait::WalkingPatternGenerator wpg(plan, c.wpg);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream f(path);
  f << "t_s,com_x_m,com_y_m,zmp_x_m,zmp_y_m,fz_left_N,fz_right_N,fx_left_N,fx_right_N,"
       "zmp_left_x_m,zmp_right_x_m,ankle_left_x_m,ankle_right_x_m\n";
  double roll = 0;  // mean heel-to-toe travel of the ZMP over the walking steps
  int rolled = 0;
  const auto& steps = plan.footsteps();
  for (std::size_t i = 3; i + 2 < steps.size(); ++i) {
    const auto a = wpg.target(steps[i].side, steps[i].land_s + 1e-3);
    const auto b = wpg.target(steps[i].side, steps[i].lift_s - 1e-3);
    if (a && b) {
      roll += b->zmp_m.x() - a->zmp_m.x();
      ++rolled;
    }
  }
  for (double t = 0; t <= plan.duration_s(); t += 0.005) {
    const Eigen::Vector3d com = wpg.com_m(t);
    const Eigen::Vector2d z = wpg.global_zmp_m(t);
    f << t << ',' << com.x() << ',' << com.y() << ',' << z.x() << ',' << z.y();
    std::array<plantar::gait::FootTarget, 2> ft{};
    std::array<double, 2> ankle{NAN, NAN};
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      const auto i = static_cast<std::size_t>(side);
      if (const auto target = wpg.target(side, t)) {
        ft[i] = *target;
        ankle[i] = plan.stance(side, t) != nullptr ? plan.stance(side, t)->xy_m.x() : NAN;
      } else {
        ft[i].zmp_m.setConstant(NAN);
      }
    }
    f << ',' << ft[0].force_N.z() << ',' << ft[1].force_N.z() << ',' << ft[0].force_N.x() << ','
      << ft[1].force_N.x() << ',' << ft[0].zmp_m.x() << ',' << ft[1].zmp_m.x() << ',' << ankle[0]
      << ',' << ankle[1] << '\n';
  }
  return {{"lambda", c.wpg.lambda},
          {"epsilon", c.wpg.epsilon},
          {"footsteps", steps.size()},
          {"generation_ms", ms},
          {"cost_x", wpg.report().cost[0]},
          {"cost_y", wpg.report().cost[1]},
          {"mean_heel_to_toe_travel_m", rolled > 0 ? roll / rolled : 0.0}};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
    fs::create_directories(args.out_dir);
    const plantar::test::GaitConfig config = plantar::test::load_gait_config();
    const Push none;
    const Push push{config.experiment.push_force_N, config.experiment.push_start_s,
                    config.experiment.push_duration_s};
    std::cerr << "walking: MPC...\n";
    const WalkRun mpc = plantar::test::run_walk(config, StanceMode::kMpc, none);
    std::cerr << "walking: VMC...\n";
    const WalkRun vmc = plantar::test::run_walk(config, StanceMode::kVmc, none);
    std::cerr << "walking: pushes...\n";
    const WalkRun mpc_push = plantar::test::run_walk(config, StanceMode::kMpc, push);
    const WalkRun vmc_push = plantar::test::run_walk(config, StanceMode::kVmc, push);
    write_csv(args.out_dir / "mpc.csv", mpc);
    write_csv(args.out_dir / "vmc.csv", vmc);
    write_csv(args.out_dir / "mpc_push.csv", mpc_push);
    write_csv(args.out_dir / "vmc_push.csv", vmc_push);
    const double impulse =
        config.experiment.push_force_N.norm() * config.experiment.push_duration_s;
    nlohmann::json summary;
    summary["steps"] = mpc.touchdowns.size();
    summary["speed_mps"] = mpc.speed_mps;
    summary["pitch_max_deg"] = mpc.pitch_max_deg;
    summary["roll_max_deg"] = mpc.roll_max_deg;
    summary["com_rmse_m"] = mpc.com_rmse_m;
    summary["fallen"] = mpc.fallen;
    summary["bar_tilt_deg"] = kSeedTiltBar_deg;  // the seed: pitch and roll within +-3 deg
    const bool bar_met = !mpc.fallen && mpc.pitch_max_deg <= kSeedTiltBar_deg &&
                         mpc.roll_max_deg <= kSeedTiltBar_deg;
    summary["bar_met"] = bar_met;
    const auto [peak, mean_single] = foot_forces(mpc);
    summary["foot_fz_peak_N"] = peak;
    summary["foot_fz_mean_single_support_N"] = mean_single;
    summary["weight_N"] = config.robot.mass_kg * config.robot.gravity_mps2;
    summary["mpc"] = run_json(mpc);
    summary["vmc"] = run_json(vmc);
    summary["push"]["impulse_Ns"] = impulse;
    summary["push"]["force_N"] = {config.experiment.push_force_N.x(),
                                  config.experiment.push_force_N.y(),
                                  config.experiment.push_force_N.z()};
    summary["push"]["start_s"] = config.experiment.push_start_s;
    summary["push"]["duration_s"] = config.experiment.push_duration_s;
    for (const auto& [name, run] : {std::pair<const char*, const WalkRun*>{"mpc", &mpc_push},
                                    std::pair<const char*, const WalkRun*>{"vmc", &vmc_push}}) {
      nlohmann::json j = run_json(*run);
      j["recovered"] = !run->fallen;
      summary["push"][name] = j;
    }
    // The push question (issue 10), reported, not part of the bar.
    summary["push"]["mpc_recovers_where_vmc_fails"] = !mpc_push.fallen && vmc_push.fallen;
    summary["wpg"] = write_wpg(args.out_dir / "wpg.csv", config);
    summary["mpc_knots"] = config.controller.mpc.knots;
    summary["mpc_horizon_s"] = config.controller.mpc.horizon_s;
    summary["control_period_s"] = config.control_period_s;
    std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
    print_table(args.out_dir / "table.txt", config, summary);
    plantar::test::plot(args, "plot_walking.py");
    if (mpc.fallen) {
      std::cerr << "walking: the MPC walk fell at t = " << mpc.fall_time_s
                << " s: no walking figures\n";
      return 1;
    }
    if (!bar_met) {
      std::cerr << "walking: bar not met (pitch " << mpc.pitch_max_deg << ", roll "
                << mpc.roll_max_deg << " deg; bar " << kSeedTiltBar_deg << ")\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "walking: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
