#include "plantar/sole/cache.hpp"

#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <system_error>

#include "plantar/sole/errors.hpp"

namespace plantar::sole {
namespace {

constexpr std::array<char, 8> kMagic{'P', 'L', 'S', 'O', 'L', 'E', 'C', 'S'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  }
  return h;
}

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
bool take(const std::string& in, std::size_t& at, T& v) {
  if (at + sizeof v > in.size()) {
    return false;
  }
  std::memcpy(&v, in.data() + at, sizeof v);
  at += sizeof v;
  return true;
}

std::string serialise(const CondensedSole& sole) {
  std::string out(kMagic.begin(), kMagic.end());
  put(out, kVersion);
  put(out, std::uint32_t{0});
  put(out, sole.key());
  put(out, static_cast<std::uint64_t>(sole.contact_count()));
  for (const int n : sole.contact_nodes()) {
    put(out, static_cast<std::int32_t>(n));
  }
  for (const Eigen::MatrixXd* m : {&sole.compliance(), &sole.surface_stiffness()}) {
    out.append(reinterpret_cast<const char*>(m->data()),
               static_cast<std::size_t>(m->size()) * sizeof(double));
  }
  put(out, fnv1a(out));
  return out;
}

// The stored sole, or an empty optional with the reason in `why`.
std::optional<CondensedSole> deserialise(const std::string& in, const TetMesh& mesh,
                                         const IsotropicMaterial& material, std::string& why) {
  std::size_t at = 0;
  std::array<char, 8> magic{};
  std::uint32_t version = 0, reserved = 0;
  std::uint64_t key = 0, count = 0, checksum = 0;
  const bool header = take(in, at, magic) && magic == kMagic && take(in, at, version) &&
                      version == kVersion && take(in, at, reserved) && take(in, at, key) &&
                      take(in, at, count);
  if (!header) {
    why = "not a version-1 sole cache file";
    return std::nullopt;
  }
  const std::vector<int> nodes = contact_nodes(mesh);
  if (key != condensation_key(mesh, material) || count != nodes.size()) {
    why = "made for another mesh or material";
    return std::nullopt;
  }
  const auto n = 3 * static_cast<Eigen::Index>(count);
  const std::size_t expected = at + count * 4 + 2 * static_cast<std::size_t>(n * n) * 8 + 8;
  if (in.size() != expected) {
    why = "wrong size (truncated?)";
    return std::nullopt;
  }
  std::memcpy(&checksum, in.data() + in.size() - 8, 8);
  if (checksum != fnv1a(in.substr(0, in.size() - 8))) {
    why = "checksum mismatch (damaged)";
    return std::nullopt;
  }
  for (const int node : nodes) {
    std::int32_t stored = 0;
    take(in, at, stored);
    if (stored != node) {
      why = "other contact nodes";
      return std::nullopt;
    }
  }
  Eigen::MatrixXd c(n, n), k(n, n);
  for (Eigen::MatrixXd* m : {&c, &k}) {
    std::memcpy(m->data(), in.data() + at, static_cast<std::size_t>(n * n) * 8);
    at += static_cast<std::size_t>(n * n) * 8;
  }
  try {
    return CondensedSole::from_matrices(mesh, material, std::move(c), std::move(k));
  } catch (const FactorizationError& e) {
    why = e.what();
    return std::nullopt;
  }
}

bool is_inside(const std::filesystem::path& dir, const std::filesystem::path& root) {
  const auto rel = dir.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}

// Writes atomically; returns an empty string or what went wrong.
std::string store(const std::filesystem::path& file, const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  if (ec) {
    return "cannot create " + file.parent_path().string() + ": " + ec.message();
  }
  const auto tmp = file.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.good()) {
      std::filesystem::remove(tmp, ec);
      return "cannot write " + tmp;
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return "cannot rename to " + file.string();
  }
  return {};
}

}  // namespace

std::filesystem::path default_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && std::filesystem::path(xdg).is_absolute()) {
    return std::filesystem::path(xdg) / "plantar" / "sole";
  }
  const char* home = std::getenv("HOME");
  if (home != nullptr && std::filesystem::path(home).is_absolute()) {
    return std::filesystem::path(home) / ".cache" / "plantar" / "sole";
  }
  return std::filesystem::temp_directory_path() / "plantar-sole-cache";
}

void check_cache_dir(const std::filesystem::path& dir) {
  const auto abs = std::filesystem::weakly_canonical(std::filesystem::absolute(dir));
  const auto root = std::filesystem::weakly_canonical(PLANTAR_SOURCE_DIR);
  if (is_inside(abs, root) && !is_inside(abs, root / "out") && !is_inside(abs, root / "build")) {
    throw ConfigError("cache directory " + abs.string() +
                      " is inside the source tree; use out/, build/ or a directory outside it");
  }
}

const char* to_string(CacheOutcome outcome) {
  switch (outcome) {
    case CacheOutcome::kDisabled:
      return "disabled";
    case CacheOutcome::kHit:
      return "hit";
    case CacheOutcome::kStored:
      return "stored";
    case CacheOutcome::kReplaced:
      return "replaced";
    case CacheOutcome::kNotStored:
      return "not stored";
  }
  return "?";
}

std::filesystem::path cache_file(const std::filesystem::path& dir, std::uint64_t key) {
  std::ostringstream name;
  name << "sole-" << std::hex;
  name.width(16);
  name.fill('0');
  name << key << ".cs";
  return dir / name.str();
}

CondensedSole load_or_compute(const TetMesh& mesh, const IsotropicMaterial& material,
                              const std::filesystem::path& dir, CacheReport* report,
                              SparseSolverKind solver, double max_condition) {
  CacheReport local;
  CacheReport& r = report != nullptr ? *report : local;
  r = CacheReport{};
  if (dir.empty()) {
    return CondensedSole::compute(mesh, material, solver, max_condition);
  }
  check_cache_dir(dir);
  validate(mesh);
  validate(material);
  r.file = cache_file(dir, condensation_key(mesh, material));
  bool existed = false;
  {
    std::ifstream in(r.file, std::ios::binary);
    if (in) {
      existed = true;
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      if (auto sole = deserialise(bytes, mesh, material, r.note)) {
        r.outcome = CacheOutcome::kHit;
        return std::move(*sole);
      }
    }
  }
  CondensedSole sole = CondensedSole::compute(mesh, material, solver, max_condition);
  const std::string failure = store(r.file, serialise(sole));
  if (!failure.empty()) {
    r.outcome = CacheOutcome::kNotStored;
    r.note = failure;
  } else {
    r.outcome = existed ? CacheOutcome::kReplaced : CacheOutcome::kStored;
  }
  return sole;
}

}  // namespace plantar::sole
