// Condensation cache: hit / store / replace / not stored, keys, the source-tree guard.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "plantar/sole/cache.hpp"
#include "plantar/sole/errors.hpp"

namespace {

using namespace plantar::sole;
namespace fs = std::filesystem;

const IsotropicMaterial kFoam{0.24e6, 0.31};

class CacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("plantar_sole_cache_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  TetMesh mesh_ = make_box_mesh({0.2, 0.1, 0.02, 6, 3, 2});
};

TEST_F(CacheTest, StoresThenLoadsTheSameMatrices) {
  CacheReport report;
  const CondensedSole a = load_or_compute(mesh_, kFoam, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kStored) << report.note;
  EXPECT_TRUE(fs::exists(report.file));
  EXPECT_EQ(report.file, cache_file(dir_, a.key()));
  const CondensedSole b = load_or_compute(mesh_, kFoam, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kHit) << report.note;
  EXPECT_EQ(a.compliance(), b.compliance());  // bit for bit
  EXPECT_EQ(a.surface_stiffness(), b.surface_stiffness());
  EXPECT_EQ(a.contact_nodes(), b.contact_nodes());
  // A loaded sole recovers the interior field like a computed one.
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(a.compliance().rows(), -5, 7);
  const auto ua = a.displacements(f);
  const auto ub = b.displacements(f);
  for (std::size_t n = 0; n < ua.size(); ++n) {
    EXPECT_LT((ua[n] - ub[n]).norm(), 1e-15);
  }
}

TEST_F(CacheTest, DisabledWithoutDirectory) {
  CacheReport report;
  load_or_compute(mesh_, kFoam, {}, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kDisabled);
}

TEST_F(CacheTest, KeyFollowsMeshAndMaterial) {
  const std::uint64_t key = condensation_key(mesh_, kFoam);
  EXPECT_NE(key, condensation_key(mesh_, IsotropicMaterial{0.24e6, 0.32}));
  EXPECT_NE(key, condensation_key(mesh_, IsotropicMaterial{0.25e6, 0.31}));
  TetMesh moved = mesh_;
  moved.nodes_m[5].x() += 1e-12;
  EXPECT_NE(key, condensation_key(moved, kFoam));
  EXPECT_NE(key, condensation_key(to_quadratic(mesh_), kFoam));
  CacheReport report;
  load_or_compute(mesh_, kFoam, dir_, &report);
  load_or_compute(mesh_, IsotropicMaterial{7e6, 0.48}, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kStored) << "another material, another file";
}

TEST_F(CacheTest, DamagedOrTruncatedFilesAreReplaced) {
  CacheReport report;
  const CondensedSole good = load_or_compute(mesh_, kFoam, dir_, &report);
  const fs::path file = report.file;
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(file) / 2));
    f.put('\x7f');
  }
  CondensedSole again = load_or_compute(mesh_, kFoam, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kReplaced);
  EXPECT_NE(report.note.find("checksum"), std::string::npos) << report.note;
  EXPECT_EQ(again.compliance(), good.compliance());
  fs::resize_file(file, fs::file_size(file) - 9);
  load_or_compute(mesh_, kFoam, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kReplaced);
  std::ofstream(file, std::ios::trunc) << "not a cache file";
  load_or_compute(mesh_, kFoam, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kReplaced);
  load_or_compute(mesh_, kFoam, dir_, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kHit);
}

TEST_F(CacheTest, UnwritableDirectoryOnlyDisablesStoring) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "a_file") << "x";
  CacheReport report;
  const CondensedSole sole = load_or_compute(mesh_, kFoam, dir_ / "a_file" / "sub", &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kNotStored);
  EXPECT_FALSE(report.note.empty());
  EXPECT_EQ(sole.compliance(), CondensedSole::compute(mesh_, kFoam).compliance());
}

TEST(CacheDirectory, NeverInsideTheSourceTree) {
  EXPECT_THROW(check_cache_dir(fs::path(PLANTAR_SOURCE_DIR) / "config"), ConfigError);
  EXPECT_THROW(check_cache_dir(fs::path(PLANTAR_SOURCE_DIR)), ConfigError);
  EXPECT_NO_THROW(check_cache_dir(fs::path(PLANTAR_SOURCE_DIR) / "out" / "cache"));
  EXPECT_NO_THROW(check_cache_dir(fs::path(PLANTAR_SOURCE_DIR) / "build" / "h" / "cache"));
  EXPECT_NO_THROW(check_cache_dir(fs::temp_directory_path() / "x"));
  EXPECT_THROW(load_or_compute(make_box_mesh({0.2, 0.1, 0.02, 2, 2, 1}), kFoam,
                               fs::path(PLANTAR_SOURCE_DIR) / "host"),
               ConfigError);
}

TEST(CacheDirectory, DefaultFollowsXdg) {
  const char* old = std::getenv("XDG_CACHE_HOME");
  const std::string saved = old != nullptr ? old : "";
  ::setenv("XDG_CACHE_HOME", "/var/tmp/xdg", 1);
  EXPECT_EQ(default_cache_dir(), fs::path("/var/tmp/xdg/plantar/sole"));
  ::setenv("XDG_CACHE_HOME", "relative", 1);
  EXPECT_NE(default_cache_dir(), fs::path("relative/plantar/sole"));
  if (old != nullptr) {
    ::setenv("XDG_CACHE_HOME", saved.c_str(), 1);
  } else {
    ::unsetenv("XDG_CACHE_HOME");
  }
}

}  // namespace
