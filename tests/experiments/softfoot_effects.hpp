// Experiment softfoot-table3, issue 26: Table III again with a ground truth that breaks the
// estimator's hypotheses in known ways, with seed 001's eq. 1 as written (W known), and the
// mounting calibration on a loaded foot (refused; what it would have cost if accepted).
#pragma once

#include <nlohmann/json.hpp>

#include <ostream>

#include "plantar/sim/softfoot_params.hpp"
#include "plantar/softfoot/estimator.hpp"

namespace plantar::test::softfoot_table3 {

// Runs every effect case on the nominal parameters (config/softfoot.toml) and prints one line
// per case to `table`; returns summary.json's "effects".
nlohmann::json run_effect_cases(const sim::SoftFootParams& nominal,
                                const softfoot::BodyAngles& nominal_unloaded, std::ostream& table);

}  // namespace plantar::test::softfoot_table3
