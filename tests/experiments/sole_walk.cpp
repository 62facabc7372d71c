// Experiment sole-walk (seed 000 §V, issue 8): ten footsteps over 0.5 m on the foam and on the
// PVC sole. For every control step the estimator finds the foot pose that gives the stance
// profile's F^d, Z^d and zero vertical torque; the ankle reference is compared with a rigid
// sole's (flat on the same footprint). Per footstep: largest ankle correction (position and
// orientation), peak deflection, contact area; swing ankles by 5th-order interpolation.
// Writes out/sole-walk/{summary.json,table.txt,*.csv,*.png}; exits 1 unless every step's pose
// meets issue 8's Newton bar (materials.<m>.newton, bar_met).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "experiment_args.hpp"
#include "plantar/sole/config.hpp"
#include "plantar/sole/errors.hpp"
#include "plantar/sole/pose.hpp"
#include "plantar/sole/walk.hpp"

namespace {

using namespace plantar::sole;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct Sample {
  double t_s;
  int step;
  Foot foot;
  StanceTarget target;
  PoseSolution solution;
  Eigen::Vector3d rigid_ankle_m;
  Eigen::Matrix3d rigid_rotation;
  double wall_ms;

  Eigen::Vector3d correction_m() const { return solution.ankle_position_m - rigid_ankle_m; }
  double orientation_correction_rad() const {
    return Eigen::AngleAxisd(rigid_rotation.transpose() * solution.pose.rotation()).angle();
  }
};

struct StepFigures {
  int step = 0;
  Foot foot = Foot::kLeft;
  double x_m = 0;
  double max_correction_mm = 0;
  Eigen::Vector3d correction_at_max_mm = Eigen::Vector3d::Zero();
  double max_correction_deg = 0;
  double peak_deflection_mm = 0;
  double max_contact_area_cm2 = 0;
};

struct MaterialRun {
  std::vector<Sample> samples;
  std::vector<StepFigures> steps;
  std::size_t peak_sample = 0;  // largest compression
  CacheReport cache;
  std::size_t tets = 0, contacts = 0;
  std::vector<Eigen::Vector3d> contact_nodes_m;  // sole frame
};

AnkleState ankle_state(const Sample& a, const Sample& b, const Sample& c, double dt) {
  // Finite differences over three consecutive samples, evaluated at `c` (backward: take-off) or
  // at `a` when called with reversed order and negative dt (forward: landing).
  const auto rpy = [](const Sample& s) {
    const auto& o = s.solution.pose.orientation;
    return Eigen::Vector3d(o.roll_rad, o.pitch_rad, o.yaw_rad);
  };
  AnkleState s;
  s.position_m = c.solution.ankle_position_m;
  s.velocity_mps = (c.solution.ankle_position_m - b.solution.ankle_position_m) / dt;
  s.acceleration_mps2 = (c.solution.ankle_position_m - 2 * b.solution.ankle_position_m +
                         a.solution.ankle_position_m) /
                        (dt * dt);
  s.rpy_rad = rpy(c);
  s.rpy_rate_rad_s = (rpy(c) - rpy(b)) / dt;
  s.rpy_acceleration_rad_s2 = (rpy(c) - 2 * rpy(b) + rpy(a)) / (dt * dt);
  return s;
}

StepFigures figures(const std::vector<Sample>& samples, std::size_t from, std::size_t to,
                    const Footstep& step, int k) {
  StepFigures f;
  f.step = k;
  f.foot = step.foot;
  f.x_m = step.position_m.x();
  for (std::size_t i = from; i < to; ++i) {
    const Sample& s = samples[i];
    const double c = s.correction_m().norm() * 1e3;
    if (c > f.max_correction_mm) {
      f.max_correction_mm = c;
      f.correction_at_max_mm = s.correction_m() * 1e3;
    }
    f.max_correction_deg =
        std::max(f.max_correction_deg, s.orientation_correction_rad() * kRadToDeg);
    f.peak_deflection_mm = std::max(f.peak_deflection_mm, s.solution.max_compression_m * 1e3);
    f.max_contact_area_cm2 = std::max(f.max_contact_area_cm2, s.solution.contact_area_m2 * 1e4);
  }
  return f;
}

MaterialRun run_material(const SoleConfig& config, const std::string& name) {
  MaterialRun run;
  const SoleMaterial& material = config.material(name);
  const CondensedSole sole = condense(config, name, &run.cache);
  run.tets = sole.mesh().element_count();
  run.contacts = sole.contact_count();
  for (const int n : sole.contact_nodes()) {
    run.contact_nodes_m.push_back(sole.mesh().nodes_m[static_cast<std::size_t>(n)]);
  }
  PoseEstimator estimator(sole, material.friction_coefficient, config.ankle_in_sole_m, config.pose,
                          config.contact);
  const HeelToToeWalk walk(config.walk);
  const double dt = config.walk.sample_period_s;
  for (std::size_t k = 1; k < walk.footsteps().size(); ++k) {
    const Footstep& step = walk.footsteps()[k];
    const std::size_t first = run.samples.size();
    estimator.begin_stance(step.position_m, step.yaw_rad);
    const Eigen::Matrix3d rigid =
        Eigen::AngleAxisd(step.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (double t = step.land_s; t <= step.takeoff_s; t += dt) {
      const auto target = walk.target(step, t);
      if (!target) {
        continue;
      }
      const auto t0 = Clock::now();
      const PoseSolution& p = estimator.step(*target);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      run.samples.push_back({t, static_cast<int>(k), step.foot, *target, p,
                             estimator.rigid_ankle_position_m(), rigid, ms});
    }
    estimator.end_stance();
    run.steps.push_back(figures(run.samples, first, run.samples.size(), step, static_cast<int>(k)));
  }
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    if (run.samples[i].solution.max_compression_m >
        run.samples[run.peak_sample].solution.max_compression_m) {
      run.peak_sample = i;
    }
  }
  return run;
}

void write_samples(const fs::path& path, const MaterialRun& run) {
  std::ofstream f(path);
  f << "t_s,step,foot,fz_N,fx_N,zmp_x_m,ankle_x_m,ankle_y_m,ankle_z_m,corr_x_mm,corr_y_mm,"
       "corr_z_mm,corr_deg,roll_deg,pitch_deg,compression_mm,area_cm2,solves,wall_ms\n";
  for (const auto& s : run.samples) {
    const auto& p = s.solution;
    const Eigen::Vector3d c = s.correction_m() * 1e3;
    f << s.t_s << ',' << s.step << ',' << (s.foot == Foot::kLeft ? "L" : "R") << ','
      << s.target.force_N.z() << ',' << s.target.force_N.x() << ',' << s.target.zmp_m.x() << ','
      << p.ankle_position_m.x() << ',' << p.ankle_position_m.y() << ',' << p.ankle_position_m.z()
      << ',' << c.x() << ',' << c.y() << ',' << c.z() << ','
      << s.orientation_correction_rad() * kRadToDeg << ','
      << p.pose.orientation.roll_rad * kRadToDeg << ',' << p.pose.orientation.pitch_rad * kRadToDeg
      << ',' << p.max_compression_m * 1e3 << ',' << p.contact_area_m2 * 1e4 << ','
      << p.contact_solves << ',' << s.wall_ms << '\n';
  }
}

// The right foot's ankle over the walk: estimator in stance, quintic swings in between.
void write_right_ankle(const fs::path& path, const MaterialRun& run, const WalkParams& walk) {
  std::ofstream f(path);
  f << "t_s,phase,ankle_x_m,ankle_z_m,pitch_deg\n";
  std::vector<std::pair<std::size_t, std::size_t>> stances;  // sample ranges of right steps
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    if (run.samples[i].foot != Foot::kRight) {
      continue;
    }
    if (stances.empty() || run.samples[i].step != run.samples[stances.back().second - 1].step) {
      stances.emplace_back(i, i + 1);
    } else {
      stances.back().second = i + 1;
    }
  }
  const double dt = walk.sample_period_s;
  for (std::size_t k = 0; k < stances.size(); ++k) {
    const auto [a, b] = stances[k];
    for (std::size_t i = a; i < b; ++i) {
      const auto& s = run.samples[i];
      f << s.t_s << ",stance," << s.solution.ankle_position_m.x() << ','
        << s.solution.ankle_position_m.z() << ','
        << s.solution.pose.orientation.pitch_rad * kRadToDeg << '\n';
    }
    if (k + 1 == stances.size() || b - a < 3) {
      continue;
    }
    const auto [c, d] = stances[k + 1];
    if (d - c < 3) {
      continue;
    }
    const auto& s = run.samples;
    const AnkleState off = ankle_state(s[b - 3], s[b - 2], s[b - 1], dt);
    const AnkleState on = ankle_state(s[c + 2], s[c + 1], s[c], -dt);
    const double t_off = s[b - 1].t_s, t_on = s[c].t_s;
    const SwingTrajectory swing(off, on, t_on - t_off, walk.swing_clearance_m);
    for (double t = t_off + dt; t < t_on; t += dt) {
      const AnkleState x = swing.at(t - t_off);
      f << t << ",swing," << x.position_m.x() << ',' << x.position_m.z() << ','
        << x.rpy_rad.y() * kRadToDeg << '\n';
    }
  }
}

void write_peak(const fs::path& path, const MaterialRun& run) {
  std::ofstream f(path);
  f << "x_m,y_m,compression_mm,force_z_N\n";
  const auto& p = run.samples[run.peak_sample].solution;
  const Eigen::Matrix3d r = p.pose.rotation();
  for (std::size_t a = 0; a < run.contact_nodes_m.size(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    const Eigen::Vector3d u =
        r.transpose() * (p.contact.position_m.segment<3>(i) - p.pose.origin_m) -
        run.contact_nodes_m[a];
    f << run.contact_nodes_m[a].x() << ',' << run.contact_nodes_m[a].y() << ',' << u.z() * 1e3
      << ',' << p.contact.force_N(i + 2) << '\n';
  }
}

// Issue 8's Newton bar, checked on every control step's solution against its target:
// |F - F^d| <= 1e-6 |F^d|, |Z - Z^d| <= 1e-6 m, |Gamma_n| <= 1e-6 N m.
constexpr double kForceBarRel = 1e-6, kZmpBar_m = 1e-6, kTorqueBar_Nm = 1e-6;

nlohmann::json newton_bar(const MaterialRun& run) {
  double force_rel = 0, zmp_m = 0, torque_Nm = 0;
  for (const auto& s : run.samples) {
    force_rel = std::max(force_rel, (s.solution.total_force_N - s.target.force_N).norm() /
                                        s.target.force_N.norm());
    zmp_m = std::max(zmp_m, (s.solution.zmp_m - s.target.zmp_m).norm());
    torque_Nm = std::max(torque_Nm, std::abs(s.solution.vertical_torque_Nm));
  }
  const bool met = !run.samples.empty() && force_rel <= kForceBarRel && zmp_m <= kZmpBar_m &&
                   torque_Nm <= kTorqueBar_Nm;
  return {{"max_force_error_rel", force_rel}, {"bar_force_error_rel", kForceBarRel},
          {"max_zmp_error_m", zmp_m},         {"bar_zmp_error_m", kZmpBar_m},
          {"max_vertical_torque_Nm", torque_Nm}, {"bar_vertical_torque_Nm", kTorqueBar_Nm},
          {"bar_met", met}};
}

nlohmann::json material_summary(const MaterialRun& run, const SoleMaterial& m) {
  nlohmann::json j;
  double corr_mm = 0, corr_deg = 0, defl_mm = 0, area = 0, wall = 0, wall_max = 0, solves = 0;
  for (const auto& s : run.steps) {
    corr_mm = std::max(corr_mm, s.max_correction_mm);
    corr_deg = std::max(corr_deg, s.max_correction_deg);
    defl_mm = std::max(defl_mm, s.peak_deflection_mm);
    area = std::max(area, s.max_contact_area_cm2);
    j["steps"].push_back({{"step", s.step},
                          {"foot", s.foot == Foot::kLeft ? "left" : "right"},
                          {"x_m", s.x_m},
                          {"max_ankle_correction_mm", s.max_correction_mm},
                          {"max_ankle_correction_deg", s.max_correction_deg},
                          {"peak_deflection_mm", s.peak_deflection_mm},
                          {"max_contact_area_cm2", s.max_contact_area_cm2}});
  }
  for (const auto& s : run.samples) {
    wall += s.wall_ms;
    wall_max = std::max(wall_max, s.wall_ms);
    solves += s.solution.contact_solves;
  }
  const double n = static_cast<double>(run.samples.size());
  j["newton"] = newton_bar(run);
  j["max_deflection_mm"] = defl_mm;
  j["max_ankle_correction_mm"] = corr_mm;
  j["max_ankle_correction_deg"] = corr_deg;
  j["max_contact_area_cm2"] = area;
  j["young_modulus_MPa"] = m.elastic.young_modulus_Pa * 1e-6;
  j["poisson_ratio"] = m.elastic.poisson_ratio;
  j["friction_coefficient"] = m.friction_coefficient;
  j["element"] = m.element == ElementOrder::kLinear ? "tet4" : "tet10";
  j["tets"] = run.tets;
  j["contacts"] = run.contacts;
  j["control_steps"] = run.samples.size();
  j["mean_contact_solves_per_step"] = solves / n;
  j["mean_step_wall_ms"] = wall / n;  // informative only: the benchmarks measure speed
  j["max_step_wall_ms"] = wall_max;
  j["cache"] = to_string(run.cache.outcome);
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
    fs::create_directories(args.out_dir);
    const SoleConfig config = load_sole_config(default_sole_config_path());
    std::ofstream table(args.out_dir / "table.txt");
    const auto print = [&](const std::string& line) {
      std::cout << line << '\n';
      table << line << '\n';
    };
    nlohmann::json summary;
    summary["walk"] = {{"footsteps", config.walk.steps},
                       {"distance_m", config.walk.steps * config.walk.step_length_m},
                       {"body_mass_kg", config.walk.body_mass_kg},
                       {"stance_profile", "built-in heel-to-toe (HeelToToeWalk)"}};
    const std::map<std::string, std::string> guessed{{"foam", "Polyethylene"},
                                                     {"pvc", "Polyvinyl chloride"}};
    std::map<std::string, MaterialRun> runs;
    for (const std::string name : {"foam", "pvc"}) {
      std::cerr << "sole-walk: " << name << "...\n";
      runs[name] = run_material(config, name);
      const MaterialRun& run = runs[name];
      summary["materials"][name] = material_summary(run, config.material(name));
      write_samples(args.out_dir / (name + "_samples.csv"), run);
      write_right_ankle(args.out_dir / (name + "_right_ankle.csv"), run, config.walk);
      write_peak(args.out_dir / (name + "_peak.csv"), run);
    }
    print("Seed 000 Table I with the deformation estimator's figures: " +
          std::to_string(config.walk.steps) + " footsteps over " +
          std::to_string(config.walk.steps * config.walk.step_length_m).substr(0, 4) +
          " m, heel-to-toe stance, " + std::to_string(config.walk.body_mass_kg).substr(0, 4) +
          " kg");
    print(
        "Material          Guessed type        E (MPa)   nu    element  max deflection (mm)  "
        "max ankle corr. (mm)  max ankle corr. (deg)  max contact area (cm2)");
    char line[320];
    for (const std::string name : {"foam", "pvc"}) {
      const auto& j = summary["materials"][name];
      std::snprintf(
          line, sizeof line, "%-17s %-18s  %7.2f  %5.2f  %-7s  %19.4f  %20.4f  %21.4f  %22.1f",
          name == "foam" ? "Flexible foam" : "Anti-shock plate", guessed.at(name).c_str(),
          j["young_modulus_MPa"].get<double>(), j["poisson_ratio"].get<double>(),
          j["element"].get<std::string>().c_str(), j["max_deflection_mm"].get<double>(),
          j["max_ankle_correction_mm"].get<double>(), j["max_ankle_correction_deg"].get<double>(),
          j["max_contact_area_cm2"].get<double>());
      print(line);
    }
    for (const std::string name : {"foam", "pvc"}) {
      print("");
      print("Per footstep, " + name + " (ankle correction = soft-sole ankle - rigid-sole ankle)");
      print(
          "step  foot   x (m)  |corr| (mm)  corr x/z at max (mm)  corr (deg)  peak defl. (mm)  "
          "contact area (cm2)");
      for (const auto& s : runs[name].steps) {
        std::snprintf(line, sizeof line,
                      "%4d  %-5s  %5.2f  %11.4f  %9.4f %9.4f  %10.4f  %15.4f  %18.1f", s.step,
                      s.foot == Foot::kLeft ? "left" : "right", s.x_m, s.max_correction_mm,
                      s.correction_at_max_mm.x(), s.correction_at_max_mm.z(), s.max_correction_deg,
                      s.peak_deflection_mm, s.max_contact_area_cm2);
        print(line);
      }
      const auto& j = summary["materials"][name];
      print("control steps " + j["control_steps"].dump() + ", mean contact solves per step " +
            std::to_string(j["mean_contact_solves_per_step"].get<double>()).substr(0, 5) +
            ", condensation cache " + j["cache"].get<std::string>());
    }
    bool bar_met = true;
    for (const std::string name : {"foam", "pvc"}) {
      const auto& nb = summary["materials"][name]["newton"];
      bar_met = bar_met && nb["bar_met"].get<bool>();
      std::snprintf(line, sizeof line,
                    "%s: every step's pose on target (|F-F^d|/|F^d| %.1e <= %.0e, |Z-Z^d| %.1e "
                    "<= %.0e m, |Gamma_n| %.1e <= %.0e N m): %s",
                    name.c_str(), nb["max_force_error_rel"].get<double>(), kForceBarRel,
                    nb["max_zmp_error_m"].get<double>(), kZmpBar_m,
                    nb["max_vertical_torque_Nm"].get<double>(), kTorqueBar_Nm,
                    nb["bar_met"].get<bool>() ? "met" : "NOT met");
      print(line);
    }
    summary["bar_met"] = bar_met;
    std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
    plantar::test::plot(args, "plot_sole_walk.py");
    if (!bar_met) {
      std::cerr << "sole-walk: the Newton bar was not met\n";
      return 1;
    }
  } catch (const std::exception& e) {  // SoleError and its kin: no figures
    std::cerr << "sole-walk: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
