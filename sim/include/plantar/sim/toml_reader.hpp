// Reading the sim's TOML configuration files: every key required, every number finite, errors
// as ConfigError naming the file and the key. Used by the sim loaders and the experiment configs.
#pragma once

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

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
    const std::vector<double> values = numbers(key, N);
    std::array<double, N> out{};
    std::copy(values.begin(), values.end(), out.begin());
    return out;
  }

  // An array of exactly `count` finite numbers.
  std::vector<double> numbers(std::string_view key, std::size_t count) const {
    const toml::array& items = array(key, count);
    std::vector<double> out;
    out.reserve(count);
    for (const auto& item : items) {
      const auto value = item.value<double>();
      if (!value || !std::isfinite(*value)) {
        fail(key, "must hold finite numbers only");
      }
      out.push_back(*value);
    }
    return out;
  }

  // An array of exactly `count` strings.
  std::vector<std::string> texts(std::string_view key, std::size_t count) const {
    const toml::array& items = array(key, count);
    std::vector<std::string> out;
    out.reserve(count);
    for (const auto& item : items) {
      const auto value = item.value<std::string>();
      if (!value) {
        fail(key, "must hold strings only");
      }
      out.push_back(*value);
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

  // A ConfigError for a key whose value the caller found unusable.
  [[noreturn]] void fail(std::string_view key, std::string_view what) const {
    throw ConfigError(file_ + ": key '" + std::string(key) + "' " + std::string(what));
  }

 private:
  const toml::array& array(std::string_view key, std::size_t count) const {
    const auto node = root_.at_path(key);
    if (!node) {
      fail(key, "is missing");
    }
    const toml::array* items = node.as_array();
    if (items == nullptr || items->size() != count) {
      fail(key, "must be an array of " + std::to_string(count) + " elements");
    }
    return *items;
  }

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

  const toml::table& root_;
  std::string file_;
};

}  // namespace plantar::sim
