#include "plantar/simnode/foot_truth.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace plantar::simnode {

FootTruth read_foot_truth(const std::string& path, double min_hold_s) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("boards") || !j.contains("start_realtime_ns")) {
    throw std::runtime_error(path + ": not a plantar-sim-imu truth file");
  }
  FootTruth t;
  t.start_realtime_ns = j["start_realtime_ns"].get<std::int64_t>();
  for (const auto& board : j["boards"]) {
    const auto& loads = board["loads"];
    for (std::size_t i = 0; i + 1 < loads.size(); ++i) {
      const auto& a = loads[i];
      const auto& b = loads[i + 1];
      const double w = a["load_N"].get<double>();
      if (!(w > 0) || b["load_N"].get<double>() != w) continue;
      if (b["t_s"].get<double>() - a["t_s"].get<double>() < min_hold_s) continue;
      FootHold h;
      h.foot = board["foot"].get<std::string>();
      h.from_s = a["t_s"].get<double>();
      h.to_s = b["t_s"].get<double>();
      h.load_N = w;
      h.tendon_N = a["tendon_N"].get<double>();
      h.pads_N = a["pads_N"].get<std::vector<double>>();
      t.holds.push_back(h);
    }
  }
  return t;
}

void compare_holds(FootTruth& truth, const std::vector<ContactSample>& samples, double settle_s) {
  for (FootHold& h : truth.holds) {
    const auto at = [&](double t_s) {
      return truth.start_realtime_ns + static_cast<std::int64_t>(t_s * 1e9);
    };
    const std::int64_t from = at(h.from_s + settle_s), to = at(h.to_s);
    h.pads_est_N.assign(h.pads_N.size(), 0.0);
    for (const ContactSample& s : samples) {
      if (s.foot != h.foot || s.stamp_ns < from || s.stamp_ns > to) continue;
      ++h.samples;
      if (!s.valid || s.pads_N.size() != h.pads_N.size()) continue;
      ++h.valid;
      h.load_est_N += s.load_N;
      h.tendon_est_N += s.tendon_N;
      for (std::size_t k = 0; k < s.pads_N.size(); ++k) h.pads_est_N[k] += s.pads_N[k];
    }
    if (h.valid == 0) continue;
    h.load_est_N /= h.valid;
    h.tendon_est_N /= h.valid;
    h.max_pad_error_N = 0;
    for (std::size_t k = 0; k < h.pads_N.size(); ++k) {
      h.pads_est_N[k] /= h.valid;
      h.max_pad_error_N = std::max(h.max_pad_error_N, std::abs(h.pads_est_N[k] - h.pads_N[k]));
    }
  }
}

}  // namespace plantar::simnode
