#include "plantar/softfoot/calibration_store.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <toml++/toml.h>

namespace plantar::softfoot {
namespace {

constexpr const char* kFormat = "plantar-softfoot-mounting-calibration";
constexpr std::int64_t kVersion = 1;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw CalibrationFileError(path + ": " + what);
}

}  // namespace

void save_mounting_calibration(const std::string& path,
                               const std::array<double, kImuCount>& offsets_rad) {
  std::string text = "# SoftFoot IMU mounting offsets (host/softfoot calibration_store.hpp)\n";
  text += std::string("format = \"") + kFormat + "\"\nversion = " + std::to_string(kVersion) +
          "\noffsets_rad = [";
  for (int i = 0; i < kImuCount; ++i) {
    if (!std::isfinite(offsets_rad[i])) {
      fail(path, "offset of IMU " + std::to_string(i) + " is not finite: not saved");
    }
    char value[40];
    std::snprintf(value, sizeof value, "%s%.17g", i == 0 ? "" : ", ", offsets_rad[i]);
    text += value;
  }
  text += "]\n";
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) fail(temporary, "cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) fail(path, "cannot replace it: " + ec.message());
}

std::array<double, kImuCount> load_mounting_calibration(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    fail(path, std::string("not a calibration file: ") + std::string(e.description()));
  }
  const auto format = root["format"].value<std::string>();
  if (!format || *format != kFormat) fail(path, std::string("key 'format' must be \"") + kFormat + "\"");
  const auto version = root["version"].value<std::int64_t>();
  if (!version || *version != kVersion) fail(path, "key 'version' must be 1");
  const toml::array* values = root["offsets_rad"].as_array();
  if (values == nullptr || values->size() != kImuCount) {
    fail(path, "key 'offsets_rad' must be an array of " + std::to_string(kImuCount) + " numbers");
  }
  std::array<double, kImuCount> offsets{};
  for (int i = 0; i < kImuCount; ++i) {
    const auto v = (*values)[static_cast<std::size_t>(i)].value<double>();
    if (!v || !std::isfinite(*v)) {
      fail(path, "key 'offsets_rad' element " + std::to_string(i) + " must be a finite number");
    }
    offsets[i] = *v;
  }
  return offsets;
}

}  // namespace plantar::softfoot
