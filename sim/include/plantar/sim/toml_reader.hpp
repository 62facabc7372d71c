// Reading the sim's TOML configuration files: every key required, every number finite, errors
// as ConfigError naming the file and the key. Used by the sim loaders and the experiment configs.
#pragma once

#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "plantar/sim/config_error.hpp"

namespace plantar::sim {

inline toml::table parse_config_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(path + ": " + std::string(e.description()) + " at line " +
                      std::to_string(e.source().begin.line));
  }
}

class TableReader {
 public:
  TableReader(const toml::table& root, std::string file) : root_(root), file_(std::move(file)) {}

  double positive(std::string_view key) const {
    const double v = number(key);
    if (!(v > 0.0)) {
      fail(key, "must be > 0");
    }
    return v;
  }

  double non_negative(std::string_view key) const {
    const double v = number(key);
    if (!(v >= 0.0)) {
      fail(key, "must be >= 0");
    }
    return v;
  }

  double any_finite(std::string_view key) const { return number(key); }

  std::string text(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    const auto value = node.value<std::string>();
    if (!value) {
      fail(key, "must be a string");
    }
    return *value;
  }

  // An array of exactly N finite numbers.
  template <std::size_t N>
  std::array<double, N> numbers(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    const toml::array* array = node.as_array();
    if (array == nullptr || array->size() != N) {
      fail(key, "must be an array of " + std::to_string(N) + " numbers");
    }
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const auto value = (*array)[i].value<double>();
      if (!value || !std::isfinite(*value)) {
        fail(key, "must hold finite numbers only");
      }
      out[i] = *value;
    }
    return out;
  }

  bool boolean(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    const auto value = node.value<bool>();
    if (!value) {
      fail(key, "must be true or false");
    }
    return *value;
  }

  int positive_integer(std::string_view key) const {
    const auto node = root_.at_path(key);
    const auto value = node.value<std::int64_t>();
    if (!node) {
      fail(key, "is missing");
    }
    if (!value || *value <= 0 || *value > 1'000'000) {
      fail(key, "must be a positive integer");
    }
    return static_cast<int>(*value);
  }

 private:
  double number(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    const auto value = node.value<double>();  // integers convert too
    if (!value || !std::isfinite(*value)) {
      fail(key, "must be a finite number");
    }
    return *value;
  }

  [[noreturn]] void fail(std::string_view key, std::string_view what) const {
    throw ConfigError(file_ + ": key '" + std::string(key) + "' " + std::string(what));
  }

  const toml::table& root_;
  std::string file_;
};

}  // namespace plantar::sim
