// config/sole.toml: the shipped values, and errors that name the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "plantar/sole/config.hpp"
#include "plantar/sole/errors.hpp"

namespace {

using namespace plantar::sole;
namespace fs = std::filesystem;

std::string shipped_text() {
  std::ifstream in(default_sole_config_path());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shipped file with `from` replaced by `to` (which must occur), written to a temp file.
std::string variant(const std::string& from, const std::string& to) {
  std::string text = shipped_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) {
    text.replace(at, from.size(), to);
  }
  const auto path =
      fs::temp_directory_path() / ("plantar_sole_config_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

void expect_config_error(const std::string& path, const std::string& key) {
  try {
    load_sole_config(path);
    ADD_FAILURE() << "no ConfigError for " << key;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(SoleConfig, ShippedFileHoldsTheDesignValues) {
  const SoleConfig c = load_sole_config(default_sole_config_path());
  EXPECT_TRUE(c.mesh_file.empty());
  EXPECT_EQ(c.box.length_m, 0.20);
  EXPECT_EQ(c.box.width_m, 0.10);
  EXPECT_EQ(c.box.thickness_m, 0.02);
  EXPECT_EQ(c.box.cells_x * c.box.cells_y * c.box.cells_z * 6, 1512);
  const auto& foam = c.material("foam");
  EXPECT_EQ(foam.elastic.young_modulus_Pa, 0.24e6);
  EXPECT_EQ(foam.elastic.poisson_ratio, 0.31);
  EXPECT_EQ(foam.element, ElementOrder::kLinear);
  const auto& pvc = c.material("pvc");
  EXPECT_EQ(pvc.elastic.young_modulus_Pa, 7e6);
  EXPECT_EQ(pvc.elastic.poisson_ratio, 0.48);
  EXPECT_EQ(pvc.element, ElementOrder::kQuadratic);
  EXPECT_EQ(c.default_material, "foam");
  EXPECT_FALSE(c.cache_dir.empty());
  EXPECT_THROW(c.material("steel"), ConfigError);
  EXPECT_EQ(c.contact.relative_tolerance, 1e-8);
  EXPECT_EQ(c.pose.force_tolerance_rel, 1e-6);
  EXPECT_EQ(c.pose.zmp_tolerance_m, 1e-6);
  EXPECT_EQ(c.pose.torque_tolerance_Nm, 1e-6);
  EXPECT_EQ(c.walk.steps, 10);
  EXPECT_NEAR(c.walk.steps * c.walk.step_length_m, 0.5, 1e-12);
}

TEST(SoleConfig, ErrorsNameTheKey) {
  expect_config_error(variant("poisson_ratio = 0.48", "poisson_ratio = 0.5"),
                      "materials.pvc.young_modulus_Pa/poisson_ratio");
  expect_config_error(variant("young_modulus_Pa = 0.24e6", "young_modulus_Pa = -1"),
                      "materials.foam.young_modulus_Pa");
  expect_config_error(variant("element = \"tet10\"", "element = \"hex8\""),
                      "materials.pvc.element");
  expect_config_error(variant("box_cells = [12, 7, 3]", "box_cells = [12, 7.5, 3]"),
                      "mesh.box_cells");
  expect_config_error(variant("box_size_m = [0.20, 0.10, 0.02]", "box_size_m = [0.20, 0.10]"),
                      "mesh.box_size_m");
  expect_config_error(variant("material = \"foam\"", "material = \"steel\""), "sole.material");
  expect_config_error(variant("friction_coefficient = 0.8", "friction_coefficient = 0"),
                      "materials.foam.friction_coefficient");
  expect_config_error(variant("max_condition = 1e13", ""), "fem.max_condition");
  expect_config_error(variant("dir = \"\"", "dir = \"" PLANTAR_SOURCE_DIR "/common\""),
                      "cache.dir");
  expect_config_error(variant("[fem]", "[fem"), ".toml:33:5:");
  expect_config_error(variant("max_sweeps = 5000", "max_sweeps = 0"), "contact.max_sweeps");
  expect_config_error(variant("friction_margin = 0.05", "friction_margin = 1.5"),
                      "pose.friction_margin");
  expect_config_error(variant("double_support_s = 0.2", "double_support_s = 0.9"), "walk");
}

TEST(SoleConfig, CondenseBothMaterialsThroughTheCache) {
  const auto dir =
      fs::temp_directory_path() / ("plantar_sole_cfg_cache_" + std::to_string(::getpid()));
  const SoleConfig c = load_sole_config(variant("dir = \"\"", "dir = \"" + dir.string() + "\""));
  EXPECT_EQ(c.cache_dir, dir);
  CacheReport report;
  const CondensedSole foam = condense(c, "foam", &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kStored) << report.note;
  EXPECT_EQ(foam.mesh().element_count(), 1512u);
  EXPECT_EQ(foam.mesh().order, ElementOrder::kLinear);
  const CondensedSole pvc = condense(c, "pvc", &report);
  EXPECT_EQ(pvc.mesh().order, ElementOrder::kQuadratic);
  EXPECT_EQ(pvc.contact_count(), foam.contact_count());
  condense(c, "pvc", &report);
  EXPECT_EQ(report.outcome, CacheOutcome::kHit);
  fs::remove_all(dir);
}

TEST(SoleConfig, MeshFromAFileRelativeToTheConfig) {
  const std::string path =
      variant("source = \"box\"", "source = \"" PLANTAR_SOLE_TEST_DATA "/block_tet4_v41.msh\"");
  const SoleConfig c = load_sole_config(path);
  EXPECT_EQ(build_mesh(c, ElementOrder::kLinear).element_count(), 12u);
  EXPECT_EQ(build_mesh(c, ElementOrder::kQuadratic).order, ElementOrder::kQuadratic);
  const SoleConfig q = load_sole_config(
      variant("source = \"box\"", "source = \"" PLANTAR_SOLE_TEST_DATA "/block_tet10_v22.msh\""));
  EXPECT_THROW(build_mesh(q, ElementOrder::kLinear), ConfigError);
}

}  // namespace
