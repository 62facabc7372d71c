// config/plantard_twin.toml against the twin (issue 25): the walking stack's joint order, the
// drives' zero offsets and node ids in plantard's configuration must be the twin's
// (sim/twin/joint_map.hpp, twin_robot.hpp), or plantard would walk a robot it misreads.
#include <gtest/gtest.h>

#include "plantar/plantard/config.hpp"
#include "plantar/sim/twin/joint_map.hpp"
#include "plantar/sim/twin/twin_robot.hpp"

namespace plantar::sim::twin {
namespace {

TEST(TwinPlantardConfig, JointOrderOffsetsAndNodeIdsAreTheTwins) {
  const plantard::PlantardConfig cfg = plantard::load_config(PLANTAR_CONFIG_DIR "/plantard_twin.toml", true);
  ASSERT_TRUE(cfg.locomotion.has_value());
  const TwinRobotConfig robot = default_twin_robot_config();
  // plantard names joints "left_hip_roll", the URDF "l_hip_roll".
  for (int j = 0; j < kJoints; ++j) {
    std::string name = cfg.locomotion->joints[j];
    name = (name.rfind("left_", 0) == 0 ? "l_" + name.substr(5) : "r_" + name.substr(6));
    EXPECT_EQ(name, kJointNames[j]) << "joint " << j;
    EXPECT_DOUBLE_EQ(cfg.locomotion->joint_offsets_rad[j], kHostOffset_rad[j]) << "joint " << j;
    const auto node = std::find_if(cfg.nodes.begin(), cfg.nodes.end(), [&](const plantard::NodeConfig& n) {
      return n.joint == cfg.locomotion->joints[j];
    });
    ASSERT_NE(node, cfg.nodes.end());
    EXPECT_EQ(node->id, robot.node_ids[j]) << "joint " << j;
  }
}

}  // namespace
}  // namespace plantar::sim::twin
