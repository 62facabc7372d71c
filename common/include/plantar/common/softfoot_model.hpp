// SoftFoot sagittal model (seed 001 §III): the bodies, joints, springs, tendon route, contact pads
// and IMU placement that the quasi-static simulator (sim/) and the posture-to-force estimator
// (host/softfoot) share, with the kinematics both need. The numbers live in config/softfoot.toml.
//
// Bodies: heel h, heel arc p, frontal arch a, metacarpus m (the four rigid bodies), the fascia
// phalanges f1..f6 (a closed chain from h to m) and the toe phalanges t1, t2 (an open chain on m).
//   - p, a and m, h are joined by pins (h-p, p-a = the ankle, a-m), each with a torsional spring.
//   - Consecutive phalanges (and h-f1, f6-m, m-t1) are Rolamite pairs: two rolling surfaces of
//     radius R whose centres keep the distance 2R (the virtual link). The geared profile makes
//     the rolling symmetric: each of the two virtual joints turns by half the relative rotation
//     θ = β_b - β_a, so the virtual link's direction is the mean of the two bodies' (plus its
//     design direction). The two ligament springs (stiffness k each, one per virtual joint)
//     store U = 2 · ½ k (θ/2)² = k θ² / 4, i.e. a torque dU/dθ = k θ / 2 between the bodies. The
//     bodies exchange a pure force at the rolling contact point (the midpoint of the virtual link):
//     no contact torque (H-2), so a pair transmits two unknown force components.
//   - One tendon runs from an anchor on h through eyelets beside every rolling centre (offset to
//     the plantar side by the pulley radius r) to an anchor on t2: tension T, length L(posture).
//   - Contact pads (rounded, radius r_pad) on h, f1..f6, m and the toe tip (H-3). Terrain is flat-
//     topped posts; frictionless contact (H-1) pushes vertically through the pad centre.
//   - The load W acts downwards at the ankle on p; a vertical guide holds the ankle's x, and the
//     leg holds p's pitch through a torsional spring (stiffness 0 = a free pin).
//
// Coordinates: the sagittal plane with x forward (heel to toe) and y up, metres. Every point is
// given in the DESIGN posture (all springs at rest, fascia and toe straight), in which every
// body's pose is (0, 0, 0); a body's pose (x, y, β) maps a design point P to x + R(β) P. Angles
// are counter-clockwise (seen from the foot's right side), so β is a body's rotation from its
// design orientation; positive β lifts the body's front.
//
// Header-only, fixed-size, no heap: usable anywhere (host, sim, firmware).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "plantar/common/quaternion.hpp"

namespace plantar::softfoot {

using Vec2 = Eigen::Vector2d;

inline constexpr int kFasciaPhalanges = 6;  // n_p
inline constexpr int kToePhalanges = 2;     // n_t

enum Body : int {
  kHeel = 0,                            // h
  kHeelArc = 1,                         // p (carries the load W at the ankle)
  kFrontArch = 2,                       // a
  kMetacarpus = 3,                      // m
  kFascia1 = 4,                         // f1 (heel side) .. f6 = 9
  kToe1 = kFascia1 + kFasciaPhalanges,  // t1
  kToe2 = kToe1 + 1,                    // t2 (tip)
  kBodyCount = kToe2 + 1
};

inline constexpr int kPinCount = 3;  // h-p, p-a (ankle), a-m
// h-f1, f1-f2, ..., f5-f6, f6-m, m-t1, t1-t2
inline constexpr int kPairCount = kFasciaPhalanges + 1 + kToePhalanges;
inline constexpr int kClosingPair = kFasciaPhalanges;  // f6-m closes the loop h-p-a-m-fascia
inline constexpr int kFirstToePair = kFasciaPhalanges + 1;
// Contact pads, in this order: heel, f1..f6, metacarpus, toe tip.
inline constexpr int kPadCount = kFasciaPhalanges + 3;
inline constexpr int kHeelPad = 0;
inline constexpr int kFirstFasciaPad = 1;
inline constexpr int kMetacarpusPad = kFasciaPhalanges + 1;
inline constexpr int kToeTipPad = kFasciaPhalanges + 2;
// Tendon: anchor on h, two eyelets per fascia phalanx, two on m, two on t1, anchor on t2.
inline constexpr int kRoutePointCount = 1 + 2 * kFasciaPhalanges + 2 + 2 * (kToePhalanges - 1) + 1;
// IMUs (seed 001 §V-A): 2 toe, 6 fascia, 5 arcs, in this order (CAN imu0..imu12).
inline constexpr int kImuCount = kToePhalanges + kFasciaPhalanges + 5;

inline constexpr std::array<const char*, kBodyCount> kBodyNames = {
    "h", "p", "a", "m", "f1", "f2", "f3", "f4", "f5", "f6", "t1", "t2"};

struct Pose2 {
  double x_m = 0;
  double y_m = 0;
  double angle_rad = 0;
};

using Poses = std::array<Pose2, kBodyCount>;
using BodyAngles = std::array<double, kBodyCount>;

struct Pin {
  int body_a = 0;
  int body_b = 0;
  Vec2 point_m = Vec2::Zero();  // design position of the axis
  double stiffness_Nm_per_rad = 0;
};

struct RollingPair {
  int body_a = 0;                  // heel side
  int body_b = 0;                  // toe side
  Vec2 centre_a_m = Vec2::Zero();  // design rolling-surface centres; |centre_b - centre_a| = 2R
  Vec2 centre_b_m = Vec2::Zero();
  double radius_m = 0;              // R
  double stiffness_Nm_per_rad = 0;  // k of each of the two virtual joints
  double design_direction_rad = 0;  // direction of centre_b - centre_a at design
};

struct Pad {
  int body = 0;
  Vec2 centre_m = Vec2::Zero();  // design centre of the rounded pad
  double radius_m = 0;
};

struct RoutePoint {
  int body = 0;
  Vec2 point_m = Vec2::Zero();  // design position of the anchor / eyelet
};

struct ImuMount {
  int body = 0;
  double mounting_angle_rad = 0;  // nominal in-plane angle of the IMU's x axis on its body
};

struct SoftFootModel {
  std::array<Pin, kPinCount> pins{};
  std::array<RollingPair, kPairCount> pairs{};
  std::array<Pad, kPadCount> pads{};
  std::array<RoutePoint, kRoutePointCount> tendon_route{};
  double tendon_stiffness_N_per_m = 0;
  double tendon_rest_length_m = 0;  // L0: slack below it (see tendon_tension_N)
  double tendon_slack_blend_m = 0;  // s0 of the C¹ slack-to-taut blend
  int load_body = kHeelArc;
  Vec2 load_point_m = Vec2::Zero();  // design position of the ankle (where W acts)
  // The leg holds p through the ankle with this torsional stiffness about p's design orientation
  // (0: a free pin, as in seed 001's model).
  double leg_ankle_stiffness_Nm_per_rad = 0;
  std::array<ImuMount, kImuCount> imus{};
};

// ---- planar geometry -------------------------------------------------------------------------

inline Vec2 direction(double angle_rad) {
  return {std::cos(angle_rad), std::sin(angle_rad)};
}

// (-v_y, v_x): the derivative of R(β) v with respect to β is perp(R(β) v).
inline Vec2 perp(const Vec2& v) {
  return {-v.y(), v.x()};
}

// z component of a × b (the moment of force b applied at lever a).
inline double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

inline Vec2 rotate(double angle_rad, const Vec2& v) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// World position of the design point `design_m` of a body at `pose`.
inline Vec2 world_point(const Pose2& pose, const Vec2& design_m) {
  return Vec2{pose.x_m, pose.y_m} + rotate(pose.angle_rad, design_m);
}

// A pose with its rotation evaluated once, for placing many points of one body.
struct Placement {
  Vec2 origin = Vec2::Zero();
  double cos = 1;
  double sin = 0;
  Vec2 operator()(const Vec2& design_m) const {
    return origin +
           Vec2{cos * design_m.x() - sin * design_m.y(), sin * design_m.x() + cos * design_m.y()};
  }
};

using Placements = std::array<Placement, kBodyCount>;

inline Placements placements(const Poses& poses) {
  Placements out{};
  for (int b = 0; b < kBodyCount; ++b) {
    out[b] = {Vec2{poses[b].x_m, poses[b].y_m}, std::cos(poses[b].angle_rad),
              std::sin(poses[b].angle_rad)};
  }
  return out;
}

// The pose that puts the body's design point `design_m` at `world_m` with orientation angle.
inline Pose2 pose_through(const Vec2& world_m, const Vec2& design_m, double angle_rad) {
  const Vec2 origin = world_m - rotate(angle_rad, design_m);
  return {origin.x(), origin.y(), angle_rad};
}

// ---- joints and springs ----------------------------------------------------------------------

inline double relative_angle_rad(const Poses& poses, int body_a, int body_b) {
  return poses[body_b].angle_rad - poses[body_a].angle_rad;
}

// Torque dU/dθ of a pin spring (U = ½ k θ²), acting -τ on body_b and +τ on body_a.
inline double pin_spring_torque_Nm(const Pin& pin, double theta_rad) {
  return pin.stiffness_Nm_per_rad * theta_rad;
}

// Torque dU/dθ of a Rolamite pair's two ligaments (U = k θ² / 4, see the header comment).
inline double pair_spring_torque_Nm(const RollingPair& pair, double theta_rad) {
  return 0.5 * pair.stiffness_Nm_per_rad * theta_rad;
}

// Torque dU/dβ_p of the leg's ankle spring on p (acting -τ on p).
inline double leg_ankle_torque_Nm(const SoftFootModel& model, double angle_p_rad) {
  return model.leg_ankle_stiffness_Nm_per_rad * angle_p_rad;
}

inline double pair_spring_energy_J(const RollingPair& pair, double theta_rad) {
  return 0.25 * pair.stiffness_Nm_per_rad * theta_rad * theta_rad;
}

// Direction of the virtual link (centre_a to centre_b) under symmetric rolling.
inline double pair_link_angle_rad(const RollingPair& pair, double angle_a_rad, double angle_b_rad) {
  return 0.5 * (angle_a_rad + angle_b_rad) + pair.design_direction_rad;
}

// World centre of body_b's rolling surface as the chain places it from body_a.
inline Vec2 pair_chain_centre_b(const RollingPair& pair, const Pose2& pose_a, double angle_b_rad) {
  return world_point(pose_a, pair.centre_a_m) +
         2.0 * pair.radius_m * direction(pair_link_angle_rad(pair, pose_a.angle_rad, angle_b_rad));
}

// Where the two rolling surfaces touch (the midpoint of the virtual link): the bodies exchange
// their force there.
inline Vec2 pair_contact_point(const RollingPair& pair, const Poses& poses,
                               const Placements& placed) {
  return placed[pair.body_a](pair.centre_a_m) +
         pair.radius_m * direction(pair_link_angle_rad(pair, poses[pair.body_a].angle_rad,
                                                       poses[pair.body_b].angle_rad));
}

inline Vec2 pair_contact_point(const RollingPair& pair, const Poses& poses) {
  const Pose2& a = poses[pair.body_a];
  return world_point(a, pair.centre_a_m) +
         pair.radius_m *
             direction(pair_link_angle_rad(pair, a.angle_rad, poses[pair.body_b].angle_rad));
}

// Residual of the pair's constraint (zero when body_b's centre sits where the chain puts it).
inline Vec2 pair_residual(const RollingPair& pair, const Poses& poses) {
  return world_point(poses[pair.body_b], pair.centre_b_m) -
         pair_chain_centre_b(pair, poses[pair.body_a], poses[pair.body_b].angle_rad);
}

// ---- tendon ----------------------------------------------------------------------------------

struct TendonGeometry {
  double length_m = 0;
  std::array<Vec2, kRoutePointCount> points_m{};
  // Force on each route point per newton of tension: e_out - e_in (anchors: one side only).
  // Equal to -dL/d(point), so the tendon's generalised force is -T dL/dq.
  std::array<Vec2, kRoutePointCount> unit_force{};
};

inline TendonGeometry tendon_geometry(const SoftFootModel& model, const Placements& placed) {
  TendonGeometry g;
  for (int k = 0; k < kRoutePointCount; ++k) {
    const RoutePoint& rp = model.tendon_route[k];
    g.points_m[k] = placed[rp.body](rp.point_m);
    g.unit_force[k] = Vec2::Zero();
  }
  for (int k = 0; k + 1 < kRoutePointCount; ++k) {
    const Vec2 seg = g.points_m[k + 1] - g.points_m[k];
    const double len = seg.norm();
    g.length_m += len;
    if (len > 1e-12) {  // eyelets of one body may coincide: no direction, no force
      const Vec2 e = seg / len;
      g.unit_force[k] += e;
      g.unit_force[k + 1] -= e;
    }
  }
  return g;
}

inline TendonGeometry tendon_geometry(const SoftFootModel& model, const Poses& poses) {
  return tendon_geometry(model, placements(poses));
}

inline double tendon_tension_N(const SoftFootModel& model, double length_m) {
  const double s = length_m - model.tendon_rest_length_m;
  const double k = model.tendon_stiffness_N_per_m, s0 = model.tendon_slack_blend_m;
  if (s <= 0) {
    return 0.0;
  }
  return s < s0 ? k * s * s / (2.0 * s0) : k * (s - 0.5 * s0);
}

// The energy whose derivative is tendon_tension_N.
inline double tendon_energy_J(const SoftFootModel& model, double length_m) {
  const double s = length_m - model.tendon_rest_length_m;
  const double k = model.tendon_stiffness_N_per_m, s0 = model.tendon_slack_blend_m;
  if (s <= 0) {
    return 0.0;
  }
  return s < s0 ? k * s * s * s / (6.0 * s0) : k * (0.5 * s * s - 0.5 * s0 * s + s0 * s0 / 6.0);
}

// The stretch at which the tension is tension_N (>= k s0 / 2 on the linear branch).
inline double tendon_stretch_for_m(const SoftFootModel& model, double tension_N) {
  const double k = model.tendon_stiffness_N_per_m, s0 = model.tendon_slack_blend_m;
  if (tension_N <= 0) {
    return 0.0;
  }
  return tension_N >= 0.5 * k * s0 ? tension_N / k + 0.5 * s0 : std::sqrt(2.0 * s0 * tension_N / k);
}

// ---- posture from body angles (the estimator's kinematics) -----------------------------------

// Poses of every body from its angle, built along the tree h -> p -> a -> m (pins),
// h -> f1 -> ... -> f6 (pairs) and m -> t1 -> t2 (pairs), with h's pin to p at its design place.
// The closing pair f6-m is not used: closure_residual says how far it is from closed.
inline Poses poses_from_angles(const SoftFootModel& model, const BodyAngles& angles) {
  Poses poses{};
  const Pin& hp = model.pins[0];
  poses[kHeel] = pose_through(hp.point_m, hp.point_m, angles[kHeel]);
  for (const Pin& pin : model.pins) {
    const Vec2 at = world_point(poses[pin.body_a], pin.point_m);
    poses[pin.body_b] = pose_through(at, pin.point_m, angles[pin.body_b]);
  }
  for (int i = 0; i < kPairCount; ++i) {
    if (i == kClosingPair) {
      continue;
    }
    const RollingPair& pair = model.pairs[i];
    const Vec2 centre = pair_chain_centre_b(pair, poses[pair.body_a], angles[pair.body_b]);
    poses[pair.body_b] = pose_through(centre, pair.centre_b_m, angles[pair.body_b]);
  }
  return poses;
}

// The loop h-p-a-m-f6..f1-h closes when the closing pair's residual vanishes (2 equations).
inline Vec2 closure_residual(const SoftFootModel& model, const Poses& poses) {
  return pair_residual(model.pairs[kClosingPair], poses);
}

// ---- IMUs ------------------------------------------------------------------------------------

// Sagittal angle of an IMU from its orientation q (IMU frame in an earth frame with z up; the
// IMU's x axis along its link, y along the joint axes, z up at zero angle): the projection of the
// 3-D rotation onto the joint plane, atan2(x_E · up, z_E · up). It does not depend on heading (a
// 6-axis Madgwick's yaw is arbitrary and drifts), unlike a projection onto a fixed world plane.
// in_plane_norm is 1 for a rotation about the joint axis (and heading) only, smaller when the
// joint axis tilts out of the horizontal.
struct ImuPlaneAngle {
  double angle_rad = 0;
  double in_plane_norm = 0;
};

inline ImuPlaneAngle imu_sagittal_angle(const Quaterniond& q) {
  const Eigen::Vector3d x_e = q.rotate(Eigen::Vector3d::UnitX());
  const Eigen::Vector3d z_e = q.rotate(Eigen::Vector3d::UnitZ());
  const double u = x_e.z(), v = z_e.z();
  return {std::atan2(u, v), std::sqrt(u * u + v * v)};
}

// The orientation of an IMU whose sagittal angle is angle_rad, on a foot with heading yaw_rad:
// Rz(yaw) Ry(-angle) (a positive angle lifts the IMU's x axis).
inline Quaterniond imu_orientation(double angle_rad, double yaw_rad = 0) {
  const Quaterniond pitch{std::cos(-0.5 * angle_rad), 0.0, std::sin(-0.5 * angle_rad), 0.0};
  const Quaterniond yaw{std::cos(0.5 * yaw_rad), 0.0, 0.0, std::sin(0.5 * yaw_rad)};
  return yaw * pitch;
}

// What the estimator consumes: one unit quaternion per IMU (IMU frame in the earth frame, as a
// Madgwick filter delivers it) and whether it may be used. Filled by the IMU board's CAN messages
// (ImuQuatA/B/C, status ok) on the robot and by the simulator in tests.
struct ImuFrame {
  std::array<Quaterniond, kImuCount> orientation{};
  std::array<bool, kImuCount> valid{};
  double time_s = 0;
};

}  // namespace plantar::softfoot
