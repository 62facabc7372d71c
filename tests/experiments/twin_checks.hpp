// The twin experiment's parts (issue 24 item 3): each check runs the twin, writes its trace to
// <out>/<name>.csv for the figure and returns its figures and bar as JSON
// {"value", "bar", "unit", "pass", "figure", ...}.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace plantar::twin_experiment {

namespace fs = std::filesystem;

inline nlohmann::json bar_entry(double value, double bar, const std::string& unit,
                                const std::string& figure, const std::string& what) {
  return {{"value", value},       {"bar", bar},       {"unit", unit},
          {"pass", value <= bar}, {"figure", figure}, {"what", what}};
}

// Torque-level fidelity (TwinPlant, no drives):
nlohmann::json check_energy(const fs::path& out);
nlohmann::json check_free_fall(const fs::path& out);
nlohmann::json check_pendulum(const fs::path& out);
nlohmann::json check_push_momentum(const fs::path& out);
// Standing under joint PD: joint torques against tau = -J^T w (host) and the contact force sum.
nlohmann::json check_standing(const fs::path& out, nlohmann::json& contact_sum);
// Firmware in the loop: the multi-rate coupling against the finer one, the two fidelities.
nlohmann::json check_coupling(const fs::path& out);

}  // namespace plantar::twin_experiment
