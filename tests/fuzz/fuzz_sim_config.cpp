// libFuzzer: arbitrary text as each of the TOML configuration files the sim and the sole
// estimator load (the first byte picks the loader): config/joint_m107.toml
// (load_pmsm_joint_params), imu_mpu9250.toml (load_imu_sensor_params), panda.toml
// (load_panda_params), softfoot.toml (load_softfoot_params) and sole.toml (load_sole_config). A
// loader either returns or throws its ConfigError (the sole's: a SoleError); any other outcome -
// another exception, a sanitizer report - is a finding. The loaders read files, so the text is
// written to a scratch file per process first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "plantar/sim/config_error.hpp"
#include "plantar/sim/mpu9250_model.hpp"
#include "plantar/sim/panda_params.hpp"
#include "plantar/sim/pmsm_joint_params.hpp"
#include "plantar/sim/softfoot_params.hpp"
#include "plantar/sole/config.hpp"
#include "plantar/sole/errors.hpp"

namespace {

const std::string& scratch_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") +
           "/plantar_fuzz_sim_config_" + std::to_string(::getpid()) + ".toml";
  }();
  return path;
}

void write_scratch(const std::uint8_t* data, std::size_t size) {
  std::ofstream out(scratch_path(), std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();  // the harness failed, not the code under test
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t which = data[0] % 5;
  write_scratch(data + 1, size - 1);
  const std::string& path = scratch_path();
  try {
    switch (which) {
      case 0:
        (void)plantar::sim::load_pmsm_joint_params(path);
        break;
      case 1:
        (void)plantar::sim::load_imu_sensor_params(path);
        break;
      case 2:
        (void)plantar::sim::load_panda_params(path);
        break;
      case 3:
        (void)plantar::sim::load_softfoot_params(path);
        break;
      default:
        (void)plantar::sole::load_sole_config(path);
        break;
    }
  } catch (const plantar::sim::ConfigError& e) {
    if (e.what()[0] == '\0') std::abort();
  } catch (const plantar::sole::SoleError& e) {
    if (e.what()[0] == '\0') std::abort();
  }
  return 0;
}
