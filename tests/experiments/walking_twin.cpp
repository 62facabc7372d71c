// Seed 003's walk judged on the MuJoCo twin (issue 25 item 5): the walking stack as plantard runs
// it (host/locomotion: floating-base KF + SRB MPC or the VMC baseline, impedance commands) on
// the twin's multibody robot (real leg masses, 4-corner foot contact, MPU-9250 trunk IMU with
// bias) with ideal drives (torque = the drive's impedance law, clamped at 360 N m). Each
// controller runs twice: on the estimate (the real path) and on the twin's truth (to tell the
// estimator's share from the controller's). 20 steps at gait.toml's 0.3 m/s.
// Bars (issue 25): no fall, >= 20 steps, trunk roll and pitch within +-3 deg, estimator velocity
// RMSE <= 0.05 m/s. Exit 1 when a bar fails.
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "experiment_args.hpp"
#include "gait_config.hpp"
#include "twin_walk.hpp"

namespace {

using namespace plantar;

struct Case {
  const char* name;
  gait::StanceMode mode;
  bool truth_state;
  double roll_kp = 0, roll_kd = 0;  // LocomotionParams::stance_roll_* (off by default)
};

int steps_landed(const gait::GaitPlan& plan, const test::TwinWalkRun& run) {
  const double end_plan_s = run.samples.empty() ? 0 : run.samples.back().plan_t_s;
  int n = 0;
  for (const gait::Footstep& f : plan.footsteps()) {
    if (f.land_s > 0 && f.land_s <= end_plan_s) ++n;
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  const test::ExperimentArgs args = test::parse_experiment_args(argc, argv);
  std::filesystem::create_directories(args.out_dir);
  test::GaitConfig cfg = test::load_gait_config();
  cfg.gait.steps = 20;  // issue 25: >= 20 steps
  // The MPC re-tuned on the twin (gait.toml's weights were tuned on the massless-leg SRB plant):
  // a hand coordinate search on the estimate path, one weight at a time over x {1000, 4000,
  // 8000}, y {2000, 8000, 12000, 20000}, roll {50, 1000, 1500, 2000, 3000}, pitch {100, 200,
  // 600, 1000, 3000}, omega {5, 20}, v_y {20, 100}, 12 steps each, keeping the setting with the
  // smallest max(|roll|, |pitch|) among those that did not fall (2026-12-24, docs/walking_twin.md).
  // The VMC's gains were not re-tuned: the comparison below is not yet a fair one.
  cfg.controller.mpc.state_weights(3) = 4000;  // x
  cfg.controller.mpc.state_weights(4) = 8000;  // y
  cfg.controller.mpc.state_weights(0) = 1000;  // roll
  const gait::GaitPlan plan(cfg.gait, cfg.robot, cfg.control_period_s);
  const sim::twin::TwinConfig twin_cfg = sim::twin::load_twin_config(sim::twin::default_twin_config_path());
  const Case cases[] = {{"mpc_estimate", gait::StanceMode::kMpc, false},
                        {"mpc_truth", gait::StanceMode::kMpc, true},
                        {"vmc_estimate", gait::StanceMode::kVmc, false},
                        {"vmc_truth", gait::StanceMode::kVmc, true},
                        // The stance-hip roll PD (walking_stack.hpp): within +-3 deg here, but it
                        // tripped a knee drive's overcurrent through the firmware (docs/walking_twin.md).
                        {"mpc_estimate_roll_pd", gait::StanceMode::kMpc, false, 800, 60}};
  nlohmann::json summary;
  summary["plan"] = {{"steps", cfg.gait.steps},
                     {"speed_mps", cfg.gait.step_length_m / (cfg.gait.single_support_s + cfg.gait.double_support_s)}};
  summary["bars"] = {{"steps_min", 20}, {"speed_min_mps", 0.27}, {"trunk_tilt_max_deg", 3.0},
                     {"velocity_rmse_max_mps", 0.05}};
  bool all_ok = true;
  std::ofstream trace(args.out_dir / "trace.csv");
  trace << "case,t_s,plan_t_s,x_m,z_m,x_est_m,roll_deg,pitch_deg,roll_est_deg,pitch_est_deg,fz_left_N,fz_right_N\n";
  std::printf("%-13s %6s %6s %6s %6s %8s %8s %8s %8s %9s\n", "case", "fallen", "steps", "dist", "speed",
              "roll_max", "pitch_max", "v_rmse", "o_rmse", "step_us");
  for (const Case& c : cases) {
    sim::twin::TwinPlant plant(twin_cfg);
    estimation::FloatingBaseKfParams kf;
    kf.leg = cfg.robot.leg;
    locomotion::LocomotionParams lp;
    lp.mode = c.mode;
    lp.stance_roll_kp_Nm_per_rad = c.roll_kp;
    lp.stance_roll_kd_Nms_per_rad = c.roll_kd;
    locomotion::WalkingStack stack(plan, cfg.controller, kf, lp);
    test::TwinWalkOptions o;
    o.truth_state = c.truth_state;
    const test::TwinWalkRun run = test::run_twin_walk(plant, stack, plan, o);
    for (std::size_t k = 0; k < run.samples.size(); k += 10) {
      const test::TwinWalkSample& s = run.samples[k];
      trace << c.name << ',' << s.t_s << ',' << s.plan_t_s << ',' << s.base_m.x() << ',' << s.base_m.z() << ','
            << s.base_est_m.x() << ',' << s.roll_rad * 180 / M_PI << ',' << s.pitch_rad * 180 / M_PI << ','
            << s.roll_est_rad * 180 / M_PI << ',' << s.pitch_est_rad * 180 / M_PI << ',' << s.force_N[0].z() << ','
            << s.force_N[1].z() << '\n';
    }
    const int steps = steps_landed(plan, run);
    const bool ok = !run.fallen && steps >= 20 && run.cruise_speed_mps >= 0.3 - 0.03 && run.roll_max_deg <= 3 && run.pitch_max_deg <= 3 &&
                    (c.truth_state || run.velocity_rmse_mps <= 0.05);
    if (!c.truth_state && c.roll_kp == 0) all_ok = all_ok && ok;  // the bar: the default real path
    summary["cases"][c.name] = {
        {"fallen", run.fallen},
        {"fall_time_s", run.fall_time_s},
        {"fall_reason", run.safe_reason},
        {"steps", steps},
        {"distance_m", run.distance_m},
        {"speed_mps", run.cruise_speed_mps},
        {"trunk_roll_max_deg", run.roll_max_deg},
        {"trunk_pitch_max_deg", run.pitch_max_deg},
        {"torque_clamps", run.torque_clamps},
        {"estimator",
         {{"velocity_rmse_mps", run.velocity_rmse_mps},
          {"height_error_rms_m", run.height_error_rms_m},
          {"orientation_error_rms_deg", run.orientation_error_rms_deg},
          {"position_drift_m", run.drift_m},
          {"drift_per_10m_m", run.distance_m > 0.1 ? run.drift_m * 10 / run.distance_m : -1}}},
        {"stack_step_us_mean", run.mean_step_us},
        {"stack_step_us_max", run.max_step_us},
        {"bar_held", ok}};
    std::printf("%-13s %6d %6d %6.2f %6.2f %8.1f %8.1f %8.3f %8.2f %9.0f\n", c.name, run.fallen, steps,
                run.distance_m, run.cruise_speed_mps,
                run.roll_max_deg, run.pitch_max_deg, run.velocity_rmse_mps, run.orientation_error_rms_deg,
                run.mean_step_us);
  }
  summary["bar_held"] = all_ok;
  std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << "\n";
  trace.close();
  test::plot(args, "plot_walking_twin.py");
  std::printf("bar (MPC and VMC on the estimate: no fall, >= 20 steps, |roll|,|pitch| <= 3 deg, v RMSE <= 0.05 m/s): %s\n",
              all_ok ? "held" : "FAILED");
  return all_ok ? 0 : 1;
}
