// Development driver: the walking stack on the twin, printing the trunk every 0.25 s.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gait_config.hpp"
#include "twin_walk.hpp"

int main(int argc, char** argv) {
  using namespace plantar;
  const test::GaitConfig cfg = test::load_gait_config();
  sim::twin::TwinPlant plant(sim::twin::load_twin_config(sim::twin::default_twin_config_path()));
  gait::GaitPlan plan(cfg.gait, cfg.robot, cfg.control_period_s);
  estimation::FloatingBaseKfParams kf;
  kf.leg = cfg.robot.leg;
  locomotion::LocomotionParams lp;
  if (argc > 1 && std::string(argv[1]) == "vmc") lp.mode = gait::StanceMode::kVmc;
  auto env = [](const char* k, double d) { const char* v = std::getenv(k); return v ? std::atof(v) : d; };
  lp.swing_kp_Nm_per_rad = env("SKP", lp.swing_kp_Nm_per_rad);
  lp.swing_kd_Nms_per_rad = env("SKD", lp.swing_kd_Nms_per_rad);
  lp.swing_cartesian_feedforward = env("SFF", 1) > 0;
  lp.stance_kd_Nms_per_rad = env("STKD", lp.stance_kd_Nms_per_rad);
  gait::ControllerParams cp = cfg.controller;
  cp.mpc.state_weights(0) = cp.mpc.state_weights(1) = env("WRP", cp.mpc.state_weights(0));
  cp.mpc.state_weights(6) = cp.mpc.state_weights(7) = env("WW", cp.mpc.state_weights(6));
  cp.mpc.state_weights(0) = env("WR", cp.mpc.state_weights(0));
  cp.mpc.state_weights(10) = env("WVY", cp.mpc.state_weights(10));
  cp.mpc.state_weights(5) = env("WZ", cp.mpc.state_weights(5));
  cp.mpc.state_weights(4) = env("WY", cp.mpc.state_weights(4));
  cp.mpc.state_weights(3) = env("WX", cp.mpc.state_weights(3));
  kf.madgwick_beta = env("BETA", kf.madgwick_beta);
  locomotion::WalkingStack stack(plan, cp, kf, lp);
  test::TwinWalkOptions o;
  for (int i = 1; i < argc; ++i) { if (std::string(argv[i]) == "truth") o.truth_state = true; if (std::string(argv[i]) == "plan") o.foot_forces = false; }
  double next = 0;
  const test::TwinWalkRun run = test::run_twin_walk(plant, stack, plan, o, [&](const test::TwinWalkSample& s) {
    if (s.t_s < next) return;
    next += (s.plan_t_s > 0.9 && s.plan_t_s < 2.2) ? 0.05 : 0.25;
    std::printf("refy %.3f t %.2f plan %.2f %s base (%.3f %.3f %.3f) est (%.3f %.3f %.3f) v %.2f/%.2f rp %.1f %.1f erp %.1f %.1f fz %.0f %.0f c %d%d\n",
                s.com_ref_m.y(), s.t_s, s.plan_t_s, locomotion::to_string(s.phase), s.base_m.x(), s.base_m.y(), s.base_m.z(),
                s.base_est_m.x(), s.base_est_m.y(), s.base_est_m.z(), s.vel_mps.x(), s.vel_est_mps.x(),
                s.roll_rad * 57.3, s.pitch_rad * 57.3, s.roll_est_rad * 57.3, s.pitch_est_rad * 57.3, s.force_N[0].z(), s.force_N[1].z(), s.contact[0], s.contact[1]);
  });
  std::printf("fallen %d at %.2f (%s) clamps %ld roll %.1f pitch %.1f vrmse %.3f orms %.2f hrms %.3f dist %.2f step %.0f/%.0f us\n",
              run.fallen, run.fall_time_s, run.safe_reason.c_str(), run.torque_clamps, run.roll_max_deg,
              run.pitch_max_deg, run.velocity_rmse_mps, run.orientation_error_rms_deg, run.height_error_rms_m, run.distance_m, run.mean_step_us, run.max_step_us);
  return run.fallen ? 1 : 0;
}
