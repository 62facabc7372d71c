// Shared by the experiment programs: `--out DIR` and the optional plot step.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

namespace plantar::test {

struct ExperimentArgs {
  std::filesystem::path out_dir = "out";
};

inline ExperimentArgs parse_experiment_args(int argc, char** argv) {
  ExperimentArgs args;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--out" && k + 1 < argc) {
      args.out_dir = argv[++k];
    } else {
      std::cerr << "usage: " << argv[0] << " [--out DIR]\n";
      std::exit(2);
    }
  }
  return args;
}

// Runs tests/experiments/<script> on the output folder; plots are optional (a missing
// matplotlib is reported, not fatal: the figures are in summary.json either way).
inline void plot(const ExperimentArgs& args, const std::string& script) {
  const std::string cmd = PLANTAR_PLOT_PYTHON " " PLANTAR_EXPERIMENTS_DIR "/" + script + " '" +
                          args.out_dir.string() + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "warning: plotting failed (is python3-matplotlib installed?)\n";
  }
}

}  // namespace plantar::test
