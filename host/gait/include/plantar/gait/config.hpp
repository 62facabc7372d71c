// config/gait.toml -> the walking stack's robot, gait and MPC parameters (the tables [robot],
// [gait] and [mpc]; the simulation's and experiments' tables are read by their own loaders,
// tests/support/gait_config.hpp). Every key read is required; an unusable value is a GaitError
// naming the file and the key.
#pragma once

#include <string>

#include "plantar/gait/params.hpp"

namespace plantar::gait {

struct GaitFile {
  RobotParams robot;
  GaitParams gait;
  MpcParams mpc;
  SwingPdParams swing;  // [swing]
  VmcParams vmc;        // [vmc]
  double control_period_s = 0.001;  // [mpc] control_period_s
};

GaitFile load_gait_file(const std::string& path);

}  // namespace plantar::gait
