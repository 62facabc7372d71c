// The twin's MJCF scene, generated from config/biped.urdf (the one source of geometry and mass)
// plus twin.toml's simulation parameters: a <freejoint/> on the trunk (MuJoCo welds a URDF's
// root to the world), joint armature/damping/frictionloss from joint_m107.toml, the ground
// plane, the feet's contact as four spheres at the sole's bottom corners, contact parameters,
// timestep and integrator (DESIGN.md §9.1 lists the URDF gotchas this works around).
//
// The URDF is checked first by MuJoCo's own URDF compiler (its error string names the element),
// then by urdfdom and by the twin's checks: the root is the trunk, exactly kJoints revolute
// joints named and chained as joint_map.hpp says (trunk -> hip roll -> hip pitch -> knee ->
// ankle -> foot per leg), finite limits with lower < upper and effort > 0, every link a mass > 0
// and a positive-definite inertia, each foot one box collision. A failure is a TwinError
// "<file>: <element>: <reason>".
#pragma once

#include <string>

#include "plantar/sim/twin/twin_config.hpp"

namespace plantar::sim::twin {

// The scene as MJCF text (TwinError on a bad URDF).
std::string make_mjcf_scene(const TwinConfig& config);

}  // namespace plantar::sim::twin
