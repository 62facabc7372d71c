// The error every sim/ configuration loader throws.
#pragma once

#include <stdexcept>

namespace plantar::sim {

// A configuration file that cannot be used: the message names the file and the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace plantar::sim
