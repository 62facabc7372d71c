// Experiment softfoot-table3's trials: the seed 001 §V setup (terrain, load, heights), one
// trial scored as the paper does (eq. 13-14) and Table III's figures over a set of trials; shared
// by the paper's run (softfoot_table3.cpp) and issue 26's effect cases (softfoot_effects.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/estimator.hpp"

namespace plantar::test::softfoot_table3 {

using softfoot::kFasciaPhalanges;

inline constexpr double kLoad_N = 12.0;
inline constexpr double kFixedTop_m = 0.013;
inline constexpr std::array<double, 4> kHeights_mm = {7, 11, 15, 19};
inline constexpr int kRepetitions = 2;               // per height: 8 trials per position
inline constexpr int kCalibrationFrames = 20;        // unloaded foot, for the mounting offsets
inline constexpr std::uint64_t kImuSeed = 20191017;  // the paper's acceptance date
inline constexpr double kHeading_rad = 0.3;
// Issue 7's bar: every position identified in >= 95 % of trials, mean |e_T| <= 5 %.
inline constexpr double kBarMinDiag_pct = 95.0;
inline constexpr double kBarMeanAbsET_pct = 5.0;

// Table III of the paper (actual rows, estimated columns, %).
inline constexpr double kPaperConfusion[6][6] = {{100, 0, 0, 0, 0, 0},      {87.5, 0, 0, 0, 0, 12.5},
                                          {0, 0, 100, 0, 0, 0},      {0, 0, 0, 87.5, 0, 12.5},
                                          {0, 0, 0, 12.5, 12.5, 75}, {0, 0, 0, 0, 0, 100}};

// The bodies the paper scores (eq. 13-14): the obstacle phalanx, metacarpus, heel.
struct Scored {
  double phalanx, metacarpus, heel;
  double sum() const { return phalanx + metacarpus + heel; }
};

struct Trial {
  int position = 0;  // 1..6
  double height_mm = 0;
  int repetition = 0;
  bool valid = false;
  std::string status;
  int identified = 0;
  Scored truth{}, estimate{};
  double e_p = 0, e_m = 0, e_h = 0, e_T = 0;  // eq. 13-14
  double load_N = 0, tendon_true_N = 0, tendon_N = 0, rcond = 0;
  bool three_contacts = false;
};

inline sim::Terrain terrain(const softfoot::SoftFootModel& m, int phalanx, double top_m) {
  return {{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[phalanx].centre_m.x(), 0.009, top_m}};
}

inline Scored scored(const std::array<double, softfoot::kPadCount>& pads, int phalanx) {
  return {pads[phalanx], pads[softfoot::kMetacarpusPad], pads[softfoot::kHeelPad]};
}

inline std::array<double, softfoot::kPadCount> pad_forces(const sim::SoftFootEquilibrium& eq) {
  std::array<double, softfoot::kPadCount> f{};
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    f[k] = eq.pads[k].force_N;
  }
  return f;
}

inline bool exactly_three_contacts(const sim::SoftFootEquilibrium& eq, int phalanx) {
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    const bool expected = k == softfoot::kHeelPad || k == softfoot::kMetacarpusPad || k == phalanx;
    if (eq.pads[k].touching != expected) {
      return false;
    }
  }
  return true;
}

inline Trial score(int position, double height_mm, int rep, const sim::SoftFootEquilibrium& eq,
            const softfoot::SoftFootEstimate& e) {
  Trial t;
  t.position = position;
  t.height_mm = height_mm;
  t.repetition = rep;
  t.valid = e.valid;
  t.status = softfoot::status_name(e.status);
  t.identified = e.forces.contact_phalanx;
  t.truth = scored(pad_forces(eq), position);
  t.estimate = scored(e.forces.contact_N, position);
  t.e_p = (t.estimate.phalanx - t.truth.phalanx) / t.truth.phalanx;
  t.e_m = (t.estimate.metacarpus - t.truth.metacarpus) / t.truth.metacarpus;
  t.e_h = (t.estimate.heel - t.truth.heel) / t.truth.heel;
  t.e_T = (t.estimate.sum() - t.truth.sum()) / t.truth.sum();
  t.load_N = e.forces.load_N;
  t.tendon_true_N = eq.tendon_tension_N;
  t.tendon_N = e.forces.tendon_N;
  t.rcond = e.rcond;
  t.three_contacts = exactly_three_contacts(eq, position);
  return t;
}

// The model with each pin and ligament stiffness scaled by a factor drawn in 1 ± spread.
inline softfoot::SoftFootModel stiffness_mismatched(softfoot::SoftFootModel m, double spread) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> factor(1.0 - spread, 1.0 + spread);
  for (auto& pin : m.pins) {
    pin.stiffness_Nm_per_rad *= factor(rng);
  }
  for (auto& pair : m.pairs) {
    pair.stiffness_Nm_per_rad *= factor(rng);
  }
  return m;
}

struct Figures {
  double confusion[6][6] = {};
  double min_diag = 100;
  double mean_abs_eT = 0;
  // Fig. 7: mean over the repetitions, [height][position].
  double e_p[4][6] = {}, e_m[4][6] = {}, e_h[4][6] = {}, e_T[4][6] = {};
  int invalid = 0;
  int not_three_contacts = 0;
};

inline Figures figures(const std::vector<Trial>& trials) {
  Figures f;
  std::array<int, 6> per_position{};
  for (const Trial& t : trials) {
    ++per_position[t.position - 1];
    f.invalid += t.valid ? 0 : 1;
    f.not_three_contacts += t.three_contacts ? 0 : 1;
    if (t.identified >= 1 && t.identified <= kFasciaPhalanges) {
      f.confusion[t.position - 1][t.identified - 1] += 1;
    }
    f.mean_abs_eT += std::abs(t.e_T) * 100.0 / static_cast<double>(trials.size());
    int h = 0;
    while (kHeights_mm[h] != t.height_mm) {
      ++h;
    }
    const int p = t.position - 1;
    f.e_p[h][p] += 100.0 * t.e_p / kRepetitions;
    f.e_m[h][p] += 100.0 * t.e_m / kRepetitions;
    f.e_h[h][p] += 100.0 * t.e_h / kRepetitions;
    f.e_T[h][p] += 100.0 * t.e_T / kRepetitions;
  }
  for (int a = 0; a < 6; ++a) {
    for (int e = 0; e < 6; ++e) {  // a position without trials counts as never identified
      f.confusion[a][e] *= per_position[a] > 0 ? 100.0 / per_position[a] : 0.0;
    }
    f.min_diag = std::min(f.min_diag, f.confusion[a][a]);
  }
  return f;
}

}  // namespace plantar::test::softfoot_table3
