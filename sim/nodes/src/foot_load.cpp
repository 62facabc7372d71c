#include "plantar/simnode/foot_load.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace plantar::simnode {

class FootLoadScenario::ImuMotion final : public sim::MotionSource {
 public:
  ImuMotion(const FootLoadScenario& s, int imu, double heading_rad)
      : s_(s), mount_(s.params_.model.imus[imu]), heading_rad_(heading_rad) {}
  sim::MotionState at(double t_s) const override {
    constexpr double kDt_s =
        1e-4;  // the rate by central difference of the (piecewise-linear) angle
    const double angle = link_angle(t_s);
    const double rate = (link_angle(t_s + kDt_s) - link_angle(t_s - kDt_s)) / (2 * kDt_s);
    sim::MotionState m;
    m.q_earth_link = softfoot::imu_orientation(angle, heading_rad_);
    // q = Rz(heading) Ry(-angle): the body rate is about the link's y axis, -angle'.
    m.omega_link_rad_s = Eigen::Vector3d(0, -rate, 0);
    m.accel_earth_mps2 = Eigen::Vector3d::Zero();
    return m;
  }

 private:
  double link_angle(double t_s) const {
    return s_.angles(t_s)[mount_.body] + mount_.mounting_angle_rad;
  }
  const FootLoadScenario& s_;
  softfoot::ImuMount mount_;
  double heading_rad_;
};

std::vector<LoadPoint> parse_load_profile(const std::string& text) {
  std::vector<LoadPoint> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto colon = item.find(':');
    char* end_t = nullptr;
    char* end_w = nullptr;
    const double t = colon == std::string::npos ? NAN : std::strtod(item.c_str(), &end_t);
    const double w =
        colon == std::string::npos ? NAN : std::strtod(item.c_str() + colon + 1, &end_w);
    const bool numbers = colon != std::string::npos && end_t == item.c_str() + colon &&
                         end_w != nullptr && *end_w == '\0' && colon + 1 < item.size();
    if (!numbers || !std::isfinite(t) || !std::isfinite(w) || t < 0 || w < 0 ||
        (!out.empty() && t <= out.back().t_s)) {
      throw std::invalid_argument("load profile item '" + item +
                                  "': want t:W with t >= 0 increasing, W >= 0 in newtons");
    }
    out.push_back({t, w});
  }
  if (out.empty()) throw std::invalid_argument("load profile is empty");
  return out;
}

sim::Terrain experiment_terrain(const softfoot::SoftFootModel& m) {
  return {{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, 0.013},
          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, 0.013},
          {m.pads[softfoot::kFirstFasciaPad + 2].centre_m.x(), 0.009, 0.015}};
}

FootLoadScenario::FootLoadScenario(const sim::SoftFootParams& params, sim::Terrain terrain,
                                   std::vector<LoadPoint> profile, double step_N)
    : params_(params), profile_(std::move(profile)) {
  if (profile_.empty()) throw std::invalid_argument("FootLoadScenario: empty load profile");
  if (!(step_N > 0)) throw std::invalid_argument("FootLoadScenario: step_N must be > 0");
  double max_N = 0;
  for (const LoadPoint& p : profile_) {
    max_N = std::max(max_N, p.load_N);
    grid_N_.push_back(p.load_N);
  }
  for (double w = 0; w < max_N; w += step_N) grid_N_.push_back(w);
  grid_N_.push_back(0);
  std::sort(grid_N_.begin(), grid_N_.end());
  grid_N_.erase(std::unique(grid_N_.begin(), grid_N_.end(),
                            [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                grid_N_.end());
  const sim::SoftFootSimulator simulator(params_);
  for (const double w : grid_N_) {
    equilibria_.push_back(w > 0 ? simulator.solve(terrain, w) : simulator.zero_load());
    grid_angles_.push_back(equilibria_.back().angles());
  }
}

std::vector<std::unique_ptr<sim::MotionSource>> FootLoadScenario::imu_motions(
    double heading_rad) const {
  std::vector<std::unique_ptr<sim::MotionSource>> out;
  for (int k = 0; k < softfoot::kImuCount; ++k) {
    out.push_back(std::make_unique<ImuMotion>(*this, k, heading_rad));
  }
  return out;
}

double FootLoadScenario::load_N(double t_s) const {
  if (t_s <= profile_.front().t_s) return profile_.front().load_N;
  for (std::size_t i = 1; i < profile_.size(); ++i) {
    if (t_s <= profile_[i].t_s) {
      const LoadPoint& a = profile_[i - 1];
      const LoadPoint& b = profile_[i];
      return a.load_N + (b.load_N - a.load_N) * (t_s - a.t_s) / (b.t_s - a.t_s);
    }
  }
  return profile_.back().load_N;
}

softfoot::BodyAngles FootLoadScenario::angles(double t_s) const {
  const double w = load_N(t_s);
  const auto upper = std::lower_bound(grid_N_.begin(), grid_N_.end(), w);
  if (upper == grid_N_.begin()) return grid_angles_.front();
  if (upper == grid_N_.end()) return grid_angles_.back();
  const auto i = static_cast<std::size_t>(upper - grid_N_.begin());
  const double f = (w - grid_N_[i - 1]) / (grid_N_[i] - grid_N_[i - 1]);
  softfoot::BodyAngles out{};
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    out[b] = grid_angles_[i - 1][b] + f * (grid_angles_[i][b] - grid_angles_[i - 1][b]);
  }
  return out;
}

const sim::SoftFootEquilibrium& FootLoadScenario::equilibrium(double load_N) const {
  std::size_t best = 0;
  for (std::size_t i = 1; i < grid_N_.size(); ++i) {
    if (std::abs(grid_N_[i] - load_N) < std::abs(grid_N_[best] - load_N)) best = i;
  }
  return equilibria_[best];
}

}  // namespace plantar::simnode
