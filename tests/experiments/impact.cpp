// Experiment impact (seed 002 §VI, issue 9): the simulated Panda hits a soft dice as fast as its
// joint limits allow. First the material is learned by RLS from an exploratory sinusoidal
// penetration and five impacts (0.15-0.35 m/s) with noisy force data (seed Fig. 3); then the
// impact-aware controller (Alg. 1: bounds, MPC, velocity task, admittance after contact)
// starts 0.46 m above the dice, against a baseline that slows down to contact (seed Fig. 4).
// Then (issue 26) the same learning and runs on plants that disagree with the RLS's massless
// Kelvin-Voigt model: Hunt-Crossley and stiffening laws, the dice's mass, a 2 or 5 ms force-sensor
// delay, and all together (summary.json `cases`; the top-level keys are the KV case's).
// Writes out/impact/{summary.json,table.txt,*.csv,*.png}; exits non-zero when it could not
// compute its figures or the bar fails: max_limit_ratio <= 1 (issue 9) and a pre-impact velocity
// above the slow-down baseline's (the headline), both on issue 9's KV plant, `bar_met`.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "experiment_args.hpp"
#include "impact_loop.hpp"
#include "impact_scenario.hpp"

namespace {

namespace fs = std::filesystem;
using namespace plantar;
using mpc::ImpactController;
using sim::PandaVector;
using test::ImpactLoop;
using test::pose_at;

constexpr double kPi = 3.14159265358979323846;

test::SoftObject soft_object(const test::ImpactScenario& sc, const Eigen::Vector3d& surface) {
  return {sc.stiffness_N_per_m, sc.damping_Ns_per_m, surface, sc.force_noise_sigma_N,
          static_cast<unsigned>(sc.seed)};
}

// Issue 26's plants that disagree with the RLS's massless Kelvin-Voigt model. Hunt-Crossley and
// the stiffening foam equal the KV law at z_r = 0.06 m / for small z (the 60 N hold sits at
// 0.06 m); the face mass is the dice's (impact.toml); the delays span a wrist sensor's filter.
struct MismatchCase {
  std::string name;
  sim::ContactMismatch mismatch;
  bool kv_law;  // the RLS's law: its alpha/beta errors against the truth are meaningful
};

std::vector<MismatchCase> mismatch_cases(const test::ImpactScenario& sc) {
  sim::ContactMismatch hc, stiff, mass, d2, d5, all;
  hc.law = sim::ContactLaw::kHuntCrossley;
  stiff.law = sim::ContactLaw::kStiffening;
  mass.object_mass_kg = sc.dice_mass_kg;
  d2.force_sensor_delay_s = 0.002;
  d5.force_sensor_delay_s = 0.005;
  all = hc;
  all.object_mass_kg = sc.dice_mass_kg;
  all.force_sensor_delay_s = 0.005;
  return {{"kelvin_voigt", {}, true},       {"hunt_crossley", hc, false},
          {"stiffening", stiff, false},     {"object_mass", mass, true},
          {"sensor_delay_2ms", d2, true},   {"sensor_delay_5ms", d5, true},
          {"hc_mass_delay_5ms", all, false}};
}

mpc::ImpactControllerConfig learning_config(const test::ImpactScenario& sc) {
  mpc::ImpactControllerConfig c = sc.controller;
  c.prior_stiffness_N_per_m = sc.learning.prior_stiffness_N_per_m;
  c.prior_damping_Ns_per_m = sc.learning.prior_damping_Ns_per_m;
  c.online_learning = true;
  return c;
}

// ---- learning (seed §V, §VI "Learning Procedure") ---------------------------------------------

struct LearningResult {
  KelvinVoigtRls<double> rls;
  double alpha_err_pct = 0, beta_err_pct = 0, penetration_data_s = 0;
  int samples = 0;
  bool ok = false;
};

LearningResult learn_material(const sim::PandaParams& params, const test::ImpactScenario& sc,
                              const Eigen::Vector3d& surface, const sim::ContactMismatch& mismatch,
                              const fs::path& csv_path) {
  const sim::PandaDynamics model = params.dynamics();
  const test::LearningPlan& lp = sc.learning;
  const Eigen::Vector3d start = surface + Eigen::Vector3d(0, 0, lp.start_gap_m);
  ImpactLoop loop(params, soft_object(sc, surface), learning_config(sc), pose_at(model, start),
                  mismatch);
  std::ofstream csv(csv_path);
  csv << "t_s,z_m,zdot_mps,force_meas_N,in_contact,alpha_hat,beta_hat\n";
  const double dt = sc.controller.dt_s;
  const double d_adm = sc.controller.admittance_damping_Ns_per_m;
  enum class Stage { kDescend, kSine, kRetreat, kImpact, kHold, kDone };
  Stage stage = Stage::kDescend;
  double stage_t = 0;
  int impact = 0;
  LearningResult out;
  for (int k = 0; stage != Stage::kDone && k < 60000; ++k) {
    const mpc::ContactTracker& tracker = loop.controller().tracker();
    const double z = tracker.state()(0);
    const double f = loop.measured_force_N();
    double v = 0;
    switch (stage) {
      case Stage::kDescend:
        v = 0.05;
        break;
      case Stage::kSine: {
        double z_ref = lp.sine_center_m * std::min(1.0, stage_t / 0.5);
        double zd_ref = stage_t < 0.5 ? lp.sine_center_m / 0.5 : 0.0;
        for (int j = 0; j < 2; ++j) {
          const double w = 2 * kPi * lp.sine_frequencies_Hz[static_cast<std::size_t>(j)];
          z_ref += lp.sine_amplitudes_m[static_cast<std::size_t>(j)] * std::sin(w * stage_t);
          zd_ref += lp.sine_amplitudes_m[static_cast<std::size_t>(j)] * w * std::cos(w * stage_t);
        }
        v = zd_ref + lp.position_gain_per_s * (z_ref - z);
        break;
      }
      case Stage::kRetreat:
        v = -lp.retreat_mps;
        break;
      case Stage::kImpact:
        v = lp.impact_velocities_mps[static_cast<std::size_t>(impact)];
        break;
      case Stage::kHold:
        v = (lp.impact_hold_force_N - f) / d_adm;
        break;
      case Stage::kDone:
        break;
    }
    const mpc::ControllerOutput& o = loop.cycle(v);
    stage_t += dt;
    const KvState<double> s = loop.controller().tracker().state();
    const bool contact = loop.controller().tracker().in_contact();
    out.samples += contact ? 1 : 0;
    const auto& est = loop.controller().rls().estimate();
    csv << loop.plant().time_s() << ',' << s(0) << ',' << s(1) << ',' << loop.measured_force_N()
        << ',' << (contact ? 1 : 0) << ',' << est(0) << ',' << est(1) << '\n';
    // Stage transitions.
    const Eigen::Vector3d tool = model.chain().forward(loop.plant().q()).translation();
    const bool above = tool.z() > surface.z() + lp.start_gap_m;
    if (stage == Stage::kDescend && o.phase == mpc::ControlPhase::kContact) {
      stage = Stage::kSine, stage_t = 0;
    } else if (stage == Stage::kSine && stage_t >= lp.sine_duration_s) {
      stage = Stage::kRetreat, stage_t = 0;
    } else if (stage == Stage::kRetreat && above && !contact) {
      stage = impact < 5 ? Stage::kImpact : Stage::kDone, stage_t = 0;
    } else if (stage == Stage::kImpact && o.phase == mpc::ControlPhase::kContact) {
      stage = Stage::kHold, stage_t = 0;
    } else if (stage == Stage::kHold && stage_t >= lp.impact_hold_s) {
      ++impact;
      stage = Stage::kRetreat, stage_t = 0;
    }
  }
  out.rls = loop.controller().rls();
  out.penetration_data_s = out.samples * dt;
  out.ok = stage == Stage::kDone && out.rls.has_estimate();
  const auto& est = out.rls.estimate();
  out.alpha_err_pct = 100.0 * std::abs(est(0) - sc.stiffness_N_per_m) / sc.stiffness_N_per_m;
  out.beta_err_pct = 100.0 * std::abs(est(1) - sc.damping_Ns_per_m) / sc.damping_Ns_per_m;
  return out;
}

// ---- impact runs (seed Fig. 4) ----------------------------------------------------------------

struct RunResult {
  double pre_impact_velocity_mps = 0, contact_time_s = -1, detect_time_s = -1;
  double peak_force_N = 0, final_force_N = 0, max_limit_ratio = 0, max_penetration_m = 0;
  bool contact = false;
  int fallbacks = 0, saturated = 0;
  // The learned KV model against the true contact force over the run's contact samples.
  double rls_force_rms_error_N = 0, rls_force_max_error_N = 0;
  // Where the largest ratio happens: up to 10 ms after touch (the impact) and later (in contact).
  double impact_limit_ratio = 0, post_impact_limit_ratio = 0;
  Eigen::Vector3d max_ratios = Eigen::Vector3d::Zero();  // qd, qdd, tau over the run
};

void write_plan(std::ofstream& csv, const std::string& label, double t0, const mpc::MpcPlan& plan,
                double dt) {
  for (Eigen::Index i = 0; i < plan.zdot_mps.size(); ++i) {
    const double force = i < plan.force_N.size() ? plan.force_N[i] : std::nan("");
    csv << label << ',' << t0 + static_cast<double>(i) * dt << ',' << plan.zdot_mps[i] << ','
        << plan.z_m[i] << ',' << force << '\n';
  }
}

RunResult run_impact(const sim::PandaParams& params, const test::ImpactScenario& sc,
                     const LearningResult& learned, mpc::ApproachMode mode,
                     const Eigen::Vector3d& surface, const sim::ContactMismatch& mismatch,
                     const fs::path& csv_path, std::ofstream* plans) {
  mpc::ImpactControllerConfig config = sc.controller;
  config.approach = mode;
  config.baseline = sc.baseline;
  config.baseline.surface_point_m = surface;
  config.prior_stiffness_N_per_m = learned.rls.estimate()(0);
  config.prior_damping_Ns_per_m = learned.rls.estimate()(1);
  ImpactLoop loop(params, soft_object(sc, surface), config,
                  pose_at(params.dynamics(), sc.start_tool_m), mismatch);
  double err2 = 0;
  int contact_samples = 0;
  loop.controller().set_learning_state(learned.rls);
  std::ofstream csv(csv_path);
  csv << "t_s,v_mps,v_bound_mps,v_ref_mps,force_N,force_meas_N,z_m,m_eff_kg,ratio_qd,ratio_qdd,"
         "ratio_tau,contact,bounds_status,mpc_status\n";
  RunResult r;
  const int steps = static_cast<int>(std::lround(sc.duration_s / sc.controller.dt_s));
  const double plan_times[] = {0.0, 0.3, 0.6};
  std::size_t next_plan = 0;
  mpc::MpcPlan previous_plan;
  for (int k = 0; k < steps; ++k) {
    const double t = loop.plant().time_s();
    const std::size_t events_before = loop.plant().events().size();
    const mpc::ControllerOutput& o = loop.cycle();
    if (plans != nullptr && next_plan < 3 && t >= plan_times[next_plan] - 1e-9) {
      write_plan(*plans, "t=" + std::to_string(plan_times[next_plan]).substr(0, 3) + " s", t,
                 loop.controller().mpc().last_plan(), sc.controller.mpc.dt_s);
      ++next_plan;
    }
    if (o.contact_detected_now && r.detect_time_s < 0) {
      r.detect_time_s = t;
      if (plans != nullptr) write_plan(*plans, "contact", t, previous_plan, sc.controller.mpc.dt_s);
    }
    if (!r.contact && loop.plant().events().size() > events_before) {
      r.contact = true;
      r.contact_time_s = loop.plant().events()[events_before].time_s;
      r.pre_impact_velocity_mps = o.normal_velocity_mps;  // sampled within 1 ms before touch
    }
    previous_plan = loop.controller().mpc().last_plan();
    r.fallbacks += o.status == mpc::ControllerStatus::kFallback ? 1 : 0;
    r.saturated += o.status == mpc::ControllerStatus::kSaturated ? 1 : 0;
    const double f = loop.plant().contact_force_N();
    r.peak_force_N = std::max(r.peak_force_N, f);
    r.max_penetration_m = std::max(r.max_penetration_m, loop.plant().penetration_m());
    r.final_force_N = f;
    if (loop.plant().penetration_m() > 0) {
      const auto& est = learned.rls.estimate();
      const double e = est(0) * loop.plant().penetration_m() +
                       est(1) * loop.plant().penetration_rate_mps() - f;
      err2 += e * e;
      ++contact_samples;
      r.rls_force_max_error_N = std::max(r.rls_force_max_error_N, std::abs(e));
    }
    const Eigen::Vector3d& ratios = loop.last_ratios();
    r.max_ratios = r.max_ratios.cwiseMax(ratios);
    const bool after_impact = r.contact && t > r.contact_time_s + 0.01;
    (after_impact ? r.post_impact_limit_ratio : r.impact_limit_ratio) =
        std::max(after_impact ? r.post_impact_limit_ratio : r.impact_limit_ratio, ratios.maxCoeff());
    csv << t << ',' << o.normal_velocity_mps << ',' << o.velocity_bound_mps << ','
        << o.velocity_reference_mps << ',' << f << ',' << loop.measured_force_N() << ','
        << loop.plant().penetration_m() << ',' << o.effective_mass_kg << ',' << ratios(0) << ','
        << ratios(1) << ',' << ratios(2) << ',' << (o.phase == mpc::ControlPhase::kContact) << ','
        << mpc::to_string(o.bounds_status) << ',' << mpc::to_string(o.mpc_status) << '\n';
  }
  r.max_limit_ratio = loop.max_limit_ratio();
  r.rls_force_rms_error_N = std::sqrt(err2 / std::max(1, contact_samples));
  return r;
}

struct CaseResult {
  LearningResult learned;
  RunResult ours, base;
};

CaseResult run_case(const sim::PandaParams& params, const test::ImpactScenario& sc,
                    const Eigen::Vector3d& surface, const MismatchCase& c, const fs::path& out,
                    bool nominal) {
  CaseResult r;
  const std::string suffix = nominal ? "" : "_" + c.name;
  r.learned = learn_material(params, sc, surface, c.mismatch, out / ("learning" + suffix + ".csv"));
  std::ofstream plans;
  if (nominal) {
    plans.open(out / "plans.csv");
    plans << "label,t_s,zdot_mps,z_m,force_N\n";
  }
  r.ours = run_impact(params, sc, r.learned, mpc::ApproachMode::kMpcBound, surface, c.mismatch,
                      out / ("impact_mpc" + suffix + ".csv"), nominal ? &plans : nullptr);
  r.base = run_impact(params, sc, r.learned, mpc::ApproachMode::kSlowDown, surface, c.mismatch,
                      out / ("impact_baseline" + suffix + ".csv"), nullptr);
  return r;
}

bool computed(const CaseResult& r) {
  return r.learned.ok && r.ours.contact && r.base.contact &&
         std::isfinite(r.ours.pre_impact_velocity_mps) && std::isfinite(r.ours.max_limit_ratio);
}

// Per mismatch case: the headline figures and whether issue 9's claims survive.
nlohmann::json case_json(const CaseResult& r, const MismatchCase& c,
                         const test::ImpactScenario& sc) {
  nlohmann::json j = {{"pre_impact_velocity_mps", r.ours.pre_impact_velocity_mps},
                      {"max_limit_ratio", r.ours.max_limit_ratio},
                      {"limit_ratio_until_10ms_after_touch", r.ours.impact_limit_ratio},
                      {"limit_ratio_later_in_contact", r.ours.post_impact_limit_ratio},
                      {"max_ratio_qd_qdd_tau", {r.ours.max_ratios(0), r.ours.max_ratios(1),
                                                r.ours.max_ratios(2)}},
                      {"peak_force_N", r.ours.peak_force_N},
                      {"final_force_N", r.ours.final_force_N},
                      {"max_penetration_m", r.ours.max_penetration_m},
                      {"baseline_pre_impact_velocity_mps", r.base.pre_impact_velocity_mps},
                      {"baseline_max_limit_ratio", r.base.max_limit_ratio},
                      {"fallback_cycles", r.ours.fallbacks},
                      {"rls_alpha_N_per_m", r.learned.rls.estimate()(0)},
                      {"rls_beta_Ns_per_m", r.learned.rls.estimate()(1)},
                      {"rls_force_rms_error_N", r.ours.rls_force_rms_error_N},
                      {"rls_force_max_error_N", r.ours.rls_force_max_error_N},
                      {"computed", computed(r)},
                      {"limits_respected", r.ours.max_limit_ratio <= 1.0},
                      {"penetration_within_bound", r.ours.max_penetration_m <= sc.max_penetration_m},
                      {"faster_than_baseline",
                       r.ours.pre_impact_velocity_mps > r.base.pre_impact_velocity_mps}};
  if (c.kv_law) {
    j["rls_alpha_err_pct"] = r.learned.alpha_err_pct;
    j["rls_beta_err_pct"] = r.learned.beta_err_pct;
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  const test::ExperimentArgs args = test::parse_experiment_args(argc, argv);
  fs::create_directories(args.out_dir);
  try {
    const sim::PandaParams params = sim::load_panda_params(sim::default_panda_config_path());
    const test::ImpactScenario sc = test::load_impact_scenario(PLANTAR_CONFIG_DIR "/impact.toml");
    const Eigen::Vector3d surface = sc.start_tool_m - Eigen::Vector3d(0, 0, sc.drop_to_contact_m);
    const std::vector<MismatchCase> cases = mismatch_cases(sc);
    nlohmann::json summary;
    std::vector<CaseResult> results;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      std::cerr << "impact: " << cases[k].name << "...\n";
      results.push_back(run_case(params, sc, surface, cases[k], args.out_dir, k == 0));
      summary["cases"][cases[k].name] = case_json(results.back(), cases[k], sc);
    }
    const LearningResult& learned = results.front().learned;
    const RunResult& ours = results.front().ours;
    const RunResult& base = results.front().base;
    summary["pre_impact_velocity_mps"] = ours.pre_impact_velocity_mps;
    summary["max_limit_ratio"] = ours.max_limit_ratio;
    summary["peak_force_N"] = ours.peak_force_N;
    summary["rls_alpha_err_pct"] = learned.alpha_err_pct;
    summary["rls_beta_err_pct"] = learned.beta_err_pct;
    summary["baseline_pre_impact_velocity_mps"] = base.pre_impact_velocity_mps;
    summary["contact_time_s"] = ours.contact_time_s;
    summary["contact_detected_s"] = ours.detect_time_s;
    summary["baseline_contact_time_s"] = base.contact_time_s;
    summary["baseline_max_limit_ratio"] = base.max_limit_ratio;
    summary["final_force_N"] = ours.final_force_N;
    summary["max_penetration_m"] = ours.max_penetration_m;
    summary["penetration_bound_m"] = sc.max_penetration_m;
    summary["fallback_cycles"] = ours.fallbacks;
    summary["saturated_cycles"] = ours.saturated;
    summary["rls_alpha_N_per_m"] = learned.rls.estimate()(0);
    summary["rls_beta_Ns_per_m"] = learned.rls.estimate()(1);
    summary["true_alpha_N_per_m"] = sc.stiffness_N_per_m;
    summary["true_beta_Ns_per_m"] = sc.damping_Ns_per_m;
    summary["learning_penetration_data_s"] = learned.penetration_data_s;
    summary["paper_pre_impact_velocity_mps"] = 0.898;
    summary["bar_max_limit_ratio"] = 1.0;
    const bool bar_met = ours.max_limit_ratio <= 1.0 &&
                         ours.pre_impact_velocity_mps > base.pre_impact_velocity_mps;
    summary["bar_met"] = bar_met;

    std::ofstream table(args.out_dir / "table.txt");
    const auto print = [&](const std::string& line) {
      std::cout << line << '\n';
      table << line << '\n';
    };
    char line[200];
    print("Seed 002 soft-dice impact (simulated Panda), seed §VI / Fig. 4");
    print("                                         paper      ours   baseline");
    std::snprintf(line, sizeof line, "pre-impact velocity [m/s]             %8.3f  %8.3f  %8.3f",
                  0.898, ours.pre_impact_velocity_mps, base.pre_impact_velocity_mps);
    print(line);
    std::snprintf(line, sizeof line, "contact detected at [s]               %8.2f  %8.3f  %8.3f",
                  0.75, ours.detect_time_s, base.detect_time_s);
    print(line);
    std::snprintf(line, sizeof line, "max |value|/limit (qd, qdd, tau)      %8s  %8.3f  %8.3f",
                  "<= 1", ours.max_limit_ratio, base.max_limit_ratio);
    print(line);
    std::snprintf(line, sizeof line, "peak force [N]                        %8s  %8.1f  %8.1f", "-",
                  ours.peak_force_N, base.peak_force_N);
    print(line);
    std::snprintf(line, sizeof line, "final force [N] (desired 60)          %8s  %8.1f  %8.1f", "-",
                  ours.final_force_N, base.final_force_N);
    print(line);
    std::snprintf(line, sizeof line, "max penetration [m] (bound %.3f)      %8s  %8.3f  %8.3f",
                  sc.max_penetration_m, "-", ours.max_penetration_m, base.max_penetration_m);
    print(line);
    std::snprintf(line, sizeof line,
                  "RLS: alpha %.1f N/m (true %.0f, %.2f %%), beta %.2f N s/m (true %.0f, %.2f %%) "
                  "from %.1f s of penetration",
                  learned.rls.estimate()(0), sc.stiffness_N_per_m, learned.alpha_err_pct,
                  learned.rls.estimate()(1), sc.damping_Ns_per_m, learned.beta_err_pct,
                  learned.penetration_data_s);
    print(line);
    print("");
    print("Issue 26: the same run on plants that disagree with the RLS's massless KV model");
    print("case                pre-impact  baseline  max|.|/lim  peak F  max pen.  alpha^     "
          "beta^   KV fit rms/max  limits  pen.  faster");
    print("                       [m/s]     [m/s]                [N]     [m]     [N/m]   [N s/m]"
          "       [N]");
    for (const auto& c : cases) {
      const auto& j = summary["cases"][c.name];
      std::snprintf(line, sizeof line,
                    "%-18s  %9.3f  %8.3f  %10.3f  %6.1f  %8.3f  %8.1f  %7.2f  %6.1f / %5.1f  %-6s  "
                    "%-4s  %s",
                    c.name.c_str(), j["pre_impact_velocity_mps"].get<double>(),
                    j["baseline_pre_impact_velocity_mps"].get<double>(),
                    j["max_limit_ratio"].get<double>(), j["peak_force_N"].get<double>(),
                    j["max_penetration_m"].get<double>(), j["rls_alpha_N_per_m"].get<double>(),
                    j["rls_beta_Ns_per_m"].get<double>(), j["rls_force_rms_error_N"].get<double>(),
                    j["rls_force_max_error_N"].get<double>(),
                    j["limits_respected"].get<bool>() ? "ok" : "EXCEED",
                    j["penetration_within_bound"].get<bool>() ? "ok" : "OVER",
                    j["faster_than_baseline"].get<bool>() ? "yes" : "NO");
      print(line);
    }
    std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
    test::plot(args, "plot_impact.py");
    if (!computed(results.front())) {
      std::cerr << "impact: could not compute the nominal figures (learning ok " << learned.ok
                << ", contact " << ours.contact << "/" << base.contact << ")\n";
      return 1;
    }
    if (!bar_met) {
      std::cerr << "impact: bar not met (max_limit_ratio " << ours.max_limit_ratio
                << ", pre-impact " << ours.pre_impact_velocity_mps << " vs baseline "
                << base.pre_impact_velocity_mps << " m/s)\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "impact: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
