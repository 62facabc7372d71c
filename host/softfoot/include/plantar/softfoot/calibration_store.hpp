// A good IMU mounting calibration kept on disk (issue 26), so that a restart of the host does not
// need the foot unloaded again: SoftFootEstimator::calibrate() on the unloaded foot, then
// save_mounting_calibration(); at the next start load_mounting_calibration() and
// SoftFootEstimator::set_mounting_offsets() (which checks the mounting tolerance).
// The file is TOML: format, version and the 13 offsets in radians.
#pragma once

#include <array>
#include <stdexcept>
#include <string>

#include "plantar/common/softfoot_model.hpp"

namespace plantar::softfoot {

// A calibration file that cannot be used: the message names the file and the key.
class CalibrationFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes atomically (a temporary file renamed over `path`). Throws CalibrationFileError if an
// offset is not finite or the file cannot be written.
void save_mounting_calibration(const std::string& path,
                               const std::array<double, kImuCount>& offsets_rad);

// Reads and checks format, version and 13 finite offsets. Throws CalibrationFileError.
std::array<double, kImuCount> load_mounting_calibration(const std::string& path);

}  // namespace plantar::softfoot
