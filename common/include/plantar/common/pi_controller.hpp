// PI controller with output limits and back-calculation anti-windup (Åström & Hägglund):
//   v = kp e + I;   u = clamp(v, u_min, u_max);   I += dt (ki e + k_aw (u - v)).
// While saturated the integrator is pulled towards the value that puts v on the limit, with
// rate k_aw [1/s]; k_aw = 0 disables anti-windup (plain clamped PI, for comparison).
// A sensible default is k_aw = ki / kp (tracking time constant = integral time).
#pragma once

#include <algorithm>
#include <cmath>

namespace plantar {

template <typename T>
struct PiSettings {
  T kp{0};                 // proportional gain [output/error]
  T ki_per_s{0};           // integral gain [output/(error·s)]
  T anti_windup_per_s{0};  // back-calculation gain k_aw [1/s]
  T output_min{-T(1)};
  T output_max{T(1)};
};

template <typename T>
struct PiOutput {
  T output{0};
  bool saturated{false};  // v was outside [output_min, output_max]
  bool rejected{false};   // non-finite error or dt: output and state are those of the last step
};

template <typename T>
class PiController {
 public:
  PiController() = default;
  explicit PiController(const PiSettings<T>& s) { configure(s); }

  // Rejects non-finite or negative gains and an empty output range (keeps the old settings).
  bool configure(const PiSettings<T>& s) {
    const bool finite = std::isfinite(s.kp) && std::isfinite(s.ki_per_s) &&
                        std::isfinite(s.anti_windup_per_s) && std::isfinite(s.output_min) &&
                        std::isfinite(s.output_max);
    if (!finite || s.kp < T(0) || s.ki_per_s < T(0) || s.anti_windup_per_s < T(0) ||
        !(s.output_min <= s.output_max)) {
      return false;
    }
    // The integrator is left alone: limits may change every cycle (V_bus) and back-calculation
    // pulls it back at rate k_aw, as it does for any saturation.
    settings_ = s;
    return true;
  }

  // Output limits change at run time (e.g. the voltage limit follows V_bus).
  bool set_output_limits(T output_min, T output_max) {
    PiSettings<T> s = settings_;
    s.output_min = output_min;
    s.output_max = output_max;
    return configure(s);
  }

  void reset(T integrator = T(0)) {
    integrator_ = std::isfinite(integrator)
                      ? std::clamp(integrator, settings_.output_min, settings_.output_max)
                      : T(0);
    last_ = {};
  }

  PiOutput<T> update(T error, T dt_s) {
    if (!std::isfinite(error) || !std::isfinite(dt_s) || dt_s < T(0)) {
      PiOutput<T> held = last_;
      held.rejected = true;
      return held;
    }
    const T unsaturated = settings_.kp * error + integrator_;
    const T output = std::clamp(unsaturated, settings_.output_min, settings_.output_max);
    const T next_integrator =
        integrator_ +
        dt_s * (settings_.ki_per_s * error + settings_.anti_windup_per_s * (output - unsaturated));
    if (!std::isfinite(unsaturated) || !std::isfinite(next_integrator)) {
      // A finite but huge error overflowed: hold rather than poison the integrator.
      PiOutput<T> held = last_;
      held.rejected = true;
      return held;
    }
    integrator_ = next_integrator;
    last_ = {output, unsaturated != output, false};
    return last_;
  }

  T integrator() const { return integrator_; }
  const PiSettings<T>& settings() const { return settings_; }

 private:
  PiSettings<T> settings_{};
  T integrator_{0};
  PiOutput<T> last_{};
};

}  // namespace plantar
