// Checked access to a parsed TOML file for the sim/ configuration loaders: every key is
// required, every failure is a ConfigError naming the file and the key.
#pragma once

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "plantar/sim/config_error.hpp"

namespace plantar::sim::detail {

// Parses a file; a syntax error becomes a ConfigError with the line.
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

  // An array of exactly `count` finite numbers.
  std::vector<double> numbers(std::string_view key, std::size_t count) const {
    const toml::array* arr = array(key);
    if (arr->size() != count) {
      fail(key, "must have " + std::to_string(count) + " elements");
    }
    std::vector<double> out;
    for (const auto& node : *arr) {
      const auto value = node.value<double>();
      if (!value || !std::isfinite(*value)) {
        fail(key, "must hold finite numbers");
      }
      out.push_back(*value);
    }
    return out;
  }

  // An array of exactly `count` strings.
  std::vector<std::string> texts(std::string_view key, std::size_t count) const {
    const toml::array* arr = array(key);
    if (arr->size() != count) {
      fail(key, "must have " + std::to_string(count) + " elements");
    }
    std::vector<std::string> out;
    for (const auto& node : *arr) {
      const auto value = node.value<std::string>();
      if (!value) {
        fail(key, "must hold strings");
      }
      out.push_back(*value);
    }
    return out;
  }

  [[noreturn]] void fail(std::string_view key, std::string_view what) const {
    throw ConfigError(file_ + ": key '" + std::string(key) + "' " + std::string(what));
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

  const toml::array* array(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    const toml::array* arr = node.as_array();
    if (arr == nullptr) {
      fail(key, "must be an array");
    }
    return arr;
  }

  const toml::table& root_;
  std::string file_;
};

}  // namespace plantar::sim::detail
