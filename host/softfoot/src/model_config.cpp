#include "plantar/softfoot/model_config.hpp"

#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "plantar/common/softfoot_model_build.hpp"

namespace plantar::softfoot {
namespace {

// The reader build_softfoot_model needs: dotted keys, every value required and finite.
class Reader {
 public:
  Reader(const toml::table& root, std::string file) : root_(root), file_(std::move(file)) {}

  double positive(std::string_view key) const {
    const double v = number(key);
    if (!(v > 0.0)) fail(key, "must be > 0");
    return v;
  }
  double non_negative(std::string_view key) const {
    const double v = number(key);
    if (!(v >= 0.0)) fail(key, "must be >= 0");
    return v;
  }
  template <std::size_t N>
  std::array<double, N> numbers(std::string_view key) const {
    const toml::array& a = array(key, N);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const auto v = a[i].value<double>();
      if (!v || !std::isfinite(*v)) fail(key, "must hold finite numbers only");
      out[i] = *v;
    }
    return out;
  }
  std::vector<std::string> texts(std::string_view key, std::size_t n) const {
    std::vector<std::string> out;
    for (const toml::node& e : array(key, n)) {
      const auto v = e.value<std::string>();
      if (!v) fail(key, "must hold strings only");
      out.push_back(*v);
    }
    return out;
  }
  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    throw ModelConfigError(file_ + ": " + std::string(key) + ": " + what);
  }

 private:
  double number(std::string_view key) const {
    const auto node = root_.at_path(key);
    if (!node) fail(key, "is missing");
    const auto v = node.value<double>();
    if (!v || !std::isfinite(*v)) fail(key, "must be a finite number");
    return *v;
  }
  const toml::array& array(std::string_view key, std::size_t n) const {
    const auto node = root_.at_path(key);
    if (!node) fail(key, "is missing");
    const toml::array* a = node.as_array();
    if (a == nullptr || a->size() != n) fail(key, "must be an array of " + std::to_string(n));
    return *a;
  }
  const toml::table& root_;
  std::string file_;
};

}  // namespace

SoftFootConfig load_softfoot_config(const std::filesystem::path& path) {
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw ModelConfigError(path.string() + ":" + std::to_string(e.source().begin.line) + ": " +
                           std::string(e.description()));
  }
  const Reader r(root, path.string());
  SoftFootConfig c;
  c.model = build_softfoot_model(r);
  const auto angles = r.numbers<kBodyCount>("estimator.unloaded_angles_deg");
  for (int b = 0; b < kBodyCount; ++b) c.unloaded_angles_rad[b] = angles[b] * model_build::kDeg;
  return c;
}

}  // namespace plantar::softfoot
