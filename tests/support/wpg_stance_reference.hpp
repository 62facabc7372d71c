// Seed 000's WPG (host/gait/wpg.hpp) as the sole estimator's input (host/sole/walk.hpp): one
// sole::StanceReference per foot giving F^d(t), Z^d(t) from the pattern, nullopt in the air.
// The two libraries stay independent; this adapter is where they meet.
#pragma once

#include <optional>

#include "plantar/gait/wpg.hpp"
#include "plantar/sole/walk.hpp"

namespace plantar::test {

class WpgStanceReference : public sole::StanceReference {
 public:
  // The generator must outlive the reference.
  WpgStanceReference(const gait::WalkingPatternGenerator& wpg, LegSide side)
      : wpg_(wpg), side_(side) {}

  std::optional<sole::StanceTarget> target(double t_s) const override {
    const std::optional<gait::FootTarget> f = wpg_.target(side_, t_s);
    if (!f) {
      return std::nullopt;
    }
    sole::StanceTarget out;
    out.force_N = f->force_N;
    out.zmp_m = f->zmp_m;
    return out;
  }

 private:
  const gait::WalkingPatternGenerator& wpg_;
  LegSide side_;
};

}  // namespace plantar::test
