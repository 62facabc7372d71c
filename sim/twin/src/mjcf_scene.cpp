#include "plantar/sim/twin/mjcf_scene.hpp"

#include <mujoco/mujoco.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "plantar/sim/twin/joint_map.hpp"

namespace plantar::sim::twin {
namespace {

[[noreturn]] void fail(const TwinConfig& c, const std::string& element, const std::string& why) {
  throw TwinError(c.model_path + ": " + element + ": " + why);
}

// MuJoCo's own URDF compiler first: its message names the element (and line) it rejects.
void check_with_mujoco(const TwinConfig& c) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(c.model_path.c_str(), nullptr, error, sizeof error);
  if (m == nullptr) {
    fail(c, "MuJoCo URDF compiler", error);
  }
  mj_deleteModel(m);
}

std::string vec(double x, double y, double z) {
  std::ostringstream s;
  s.precision(17);
  s << x << ' ' << y << ' ' << z;
  return s.str();
}

std::string pose_attrs(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  std::ostringstream s;
  s.precision(17);
  s << "pos=\"" << vec(p.position.x, p.position.y, p.position.z) << "\" quat=\"" << w << ' ' << x
    << ' ' << y << ' ' << z << '"';
  return s.str();
}

void check_inertial(const TwinConfig& c, const urdf::Link& link) {
  const std::string where = "link '" + link.name + "' <inertial>";
  if (!link.inertial) {
    fail(c, where, "is missing (every link needs a mass)");
  }
  const urdf::Inertial& in = *link.inertial;
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!(std::isfinite(in.mass) && in.mass > 0)) {
    fail(c, where, "mass must be finite and > 0");
  }
  if (!inertia.allFinite()) {
    fail(c, where, "inertia must be finite");
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  if (!(ev.minCoeff() > 0) || ev(0) + ev(1) < ev(2) * (1 - 1e-9)) {
    fail(c, where, "inertia must be positive definite and satisfy the triangle inequality");
  }
}

void check_joint(const TwinConfig& c, const urdf::Joint& j, std::string_view expected_name) {
  const std::string where = "joint '" + j.name + "'";
  if (j.name != expected_name) {
    fail(c, where,
         "expected joint '" + std::string(expected_name) +
             "' here (order: L hip roll, hip pitch, knee, ankle pitch, R the same)");
  }
  if (j.type != urdf::Joint::REVOLUTE) {
    fail(c, where, "must be type=\"revolute\" (with limits)");
  }
  if (!j.limits) {
    fail(c, where + " <limit>", "is missing");
  }
  const urdf::JointLimits& l = *j.limits;
  if (!(std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower < l.upper)) {
    fail(c, where + " <limit>", "needs finite lower < upper");
  }
  if (!(std::isfinite(l.effort) && l.effort > 0)) {
    fail(c, where + " <limit>", "effort must be finite and > 0");
  }
  const double n = std::sqrt(j.axis.x * j.axis.x + j.axis.y * j.axis.y + j.axis.z * j.axis.z);
  if (!(std::abs(n - 1) < 1e-9)) {
    fail(c, where + " <axis>", "must be a unit vector");
  }
}

struct Emitter {
  const TwinConfig& c;
  std::ostringstream out;

  std::string contact_attrs() const {
    std::ostringstream s;
    s.precision(17);
    s << "condim=\"" << c.contact.condim << "\" friction=\"" << c.contact.friction
      << " 0.005 0.0001\" solref=\"" << c.contact.solref_timeconst_s << ' '
      << c.contact.solref_dampratio << "\" solimp=\"" << c.contact.solimp[0] << ' '
      << c.contact.solimp[1] << ' ' << c.contact.solimp[2] << "\"";
    return s.str();
  }

  // MJCF forbids quat with fullinertia: the URDF's inertial rotation is applied to the tensor
  // (I in the link frame = R I_origin R^T).
  void inertial(const urdf::Link& link) {
    const urdf::Inertial& in = *link.inertial;
    double x = 0, y = 0, z = 0, w = 1;
    in.origin.rotation.getQuaternion(x, y, z, w);
    const Eigen::Matrix3d r = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
    Eigen::Matrix3d i_origin;
    i_origin << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Matrix3d i_link = r * i_origin * r.transpose();
    const urdf::Vector3& p = in.origin.position;
    out.precision(17);
    out << "<inertial pos=\"" << vec(p.x, p.y, p.z) << "\" mass=\"" << in.mass
        << "\" fullinertia=\"" << i_link(0, 0) << ' ' << i_link(1, 1) << ' ' << i_link(2, 2) << ' '
        << i_link(0, 1) << ' ' << i_link(0, 2) << ' ' << i_link(1, 2) << "\"/>\n";
  }

  // Robot geoms collide with the floor only (contype 0, conaffinity 1; the floor 1, 0).
  void collisions(const urdf::Link& link, bool is_foot) {
    if (is_foot && link.collision_array.size() != 1) {
      fail(c, "link '" + link.name + "' <collision>", "a foot needs exactly one box (the sole)");
    }
    for (const auto& col : link.collision_array) {
      if (!col->geometry || col->geometry->type != urdf::Geometry::BOX) {
        fail(c, "link '" + link.name + "' <collision>", "only <box> geometry is supported");
      }
      const auto& box = static_cast<const urdf::Box&>(*col->geometry);
      const urdf::Pose& o = col->origin;
      if (!is_foot) {
        out << "<geom type=\"box\" " << pose_attrs(o) << " size=\""
            << vec(box.dim.x / 2, box.dim.y / 2, box.dim.z / 2)
            << "\" contype=\"0\" conaffinity=\"1\" " << contact_attrs() << "/>\n";
        continue;
      }
      double x = 0, y = 0, z = 0, w = 1;
      o.rotation.getQuaternion(x, y, z, w);
      if (std::abs(w) < 1 - 1e-12) {
        fail(c, "link '" + link.name + "' <collision>", "the sole box must not be rotated");
      }
      const double r = c.contact.corner_sphere_radius_m;
      const char* corner_names[] = {"heel_l", "heel_r", "toe_l", "toe_r"};
      int k = 0;
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {1.0, -1.0}) {
          out << "<geom name=\"" << link.name << '_' << corner_names[k++]
              << "\" type=\"sphere\" size=\"" << r << "\" pos=\""
              << vec(o.position.x + sx * box.dim.x / 2, o.position.y + sy * box.dim.y / 2,
                     o.position.z - box.dim.z / 2 + r)
              << "\" contype=\"0\" conaffinity=\"1\" " << contact_attrs() << "/>\n";
        }
      }
    }
  }

  void joint(const urdf::Joint& j) {
    out.precision(17);
    out << "<joint name=\"" << j.name << "\" type=\"hinge\" axis=\""
        << vec(j.axis.x, j.axis.y, j.axis.z) << "\" limited=\"true\" range=\"" << j.limits->lower
        << ' ' << j.limits->upper << "\" armature=\"" << c.armature_kgm2() << "\" damping=\""
        << (c.joint_damping ? c.viscous_Nms_per_rad : 0.0) << "\" frictionloss=\""
        << (c.joint_coulomb ? c.coulomb_Nm : 0.0) << "\"/>\n";
  }
};

// One leg: the chain of 4 joints from the trunk, emitted as nested bodies.
void emit_leg(const TwinConfig& c, const urdf::ModelInterface& model, const urdf::Joint& first,
              int leg, Emitter& e) {
  const urdf::Joint* j = &first;
  for (int k = 0; k < 4; ++k) {
    check_joint(c, *j, kJointNames[joint_index(leg, k)]);
    const auto child = model.getLink(j->child_link_name);
    check_inertial(c, *child);
    const bool foot = k == 3;
    if (foot && child->name != kFootLinks[static_cast<std::size_t>(leg)]) {
      fail(c, "link '" + child->name + "'",
           "expected the foot '" + std::string(kFootLinks[static_cast<std::size_t>(leg)]) +
               "' here");
    }
    e.out << "<body name=\"" << child->name << "\" "
          << pose_attrs(j->parent_to_joint_origin_transform) << ">\n";
    e.inertial(*child);
    e.joint(*j);
    e.collisions(*child, foot);
    if (foot) {
      if (!child->child_joints.empty()) {
        fail(c, "link '" + child->name + "'", "a foot must be the end of its leg");
      }
    } else {
      if (child->child_joints.size() != 1) {
        fail(c, "link '" + child->name + "'", "must have exactly one child joint (a serial leg)");
      }
      j = child->child_joints.front().get();
    }
  }
  for (int k = 0; k < 4; ++k) {
    e.out << "</body>\n";
  }
}

}  // namespace

std::string make_mjcf_scene(const TwinConfig& c) {
  check_with_mujoco(c);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(c.model_path);
  if (!model) {
    fail(c, "<robot>", "urdfdom could not parse the file");
  }
  const auto root = model->getRoot();
  if (!root || root->name != kTrunkLink) {
    fail(c, "<robot>", "the root link must be '" + std::string(kTrunkLink) + "'");
  }
  check_inertial(c, *root);
  if (model->joints_.size() != static_cast<std::size_t>(kJoints)) {
    fail(c, "<robot>",
         "must have exactly " + std::to_string(kJoints) + " joints, has " +
             std::to_string(model->joints_.size()));
  }
  if (root->child_joints.size() != 2) {
    fail(c, "link 'trunk'", "must have exactly two child joints (the hip rolls)");
  }
  Emitter e{c, {}};
  e.out.precision(17);
  e.out << "<mujoco model=\"" << model->getName() << "_twin\">\n"
        << "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
        << "<option timestep=\"" << c.timestep_s << "\" gravity=\"0 0 " << -c.gravity_mps2
        << "\" integrator=\"" << (c.integrator == Integrator::kEuler ? "Euler" : "implicit")
        << "\"><flag energy=\"enable\"/></option>\n"
        << "<size nconmax=\"64\" njmax=\"400\"/>\n"
        << "<worldbody>\n<geom name=\"floor\" type=\"plane\" size=\"0 0 1\" contype=\"1\" "
           "conaffinity=\"0\" "
        << e.contact_attrs() << "/>\n"
        << "<body name=\"" << root->name << "\" pos=\"0 0 1\">\n<freejoint name=\"base\"/>\n";
  e.inertial(*root);
  e.collisions(*root, false);
  for (int leg = 0; leg < 2; ++leg) {
    const std::string_view want = kJointNames[joint_index(leg, 0)];
    const urdf::Joint* first = nullptr;
    for (const auto& j : root->child_joints) {
      if (j->name == want) {
        first = j.get();
      }
    }
    if (first == nullptr) {
      fail(c, "link 'trunk'", "no child joint '" + std::string(want) + "'");
    }
    emit_leg(c, *model, *first, leg, e);
  }
  e.out << "</body>\n</worldbody>\n</mujoco>\n";
  return e.out.str();
}

}  // namespace plantar::sim::twin
