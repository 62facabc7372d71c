// The estimator's view of config/softfoot.toml: the sagittal foot model (the same construction as
// the simulator's, common/softfoot_model_build.hpp) and the posture the IMU mounting is
// calibrated against ([estimator] unloaded_angles_deg: the foot in the air, unloaded).
#pragma once

#include <filesystem>
#include <stdexcept>

#include "plantar/common/softfoot_model.hpp"

namespace plantar::softfoot {

class ModelConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SoftFootConfig {
  SoftFootModel model;
  BodyAngles unloaded_angles_rad{};  // h p a m f1..f6 t1 t2
};

// Throws ModelConfigError naming the file and the key (missing, wrong type, out of range).
SoftFootConfig load_softfoot_config(const std::filesystem::path& path);

}  // namespace plantar::softfoot
