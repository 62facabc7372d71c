// Rotations against hand-derived matrices and second methods (Quaternion::rotate, Rodrigues'
// formula, products of elementary rotations). Runs on the host and on both MCUs.
#include <cmath>

#include "plantar/common/rotations.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using plantar::Quaternion;
using plantar::RollPitchYaw;

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <typename T>
constexpr T tol() {
  return sizeof(T) == sizeof(float) ? T(4e-6) : T(1e-12);
}

template <typename T>
constexpr T kPi = T(3.14159265358979323846);

constexpr int samples() {
  return plantar::test::kOnMcu ? 200 : 5000;
}

template <typename T>
Quaternion<T> random_unit_quaternion(plantar::test::XorShift32& rng) {
  for (;;) {
    const Quaternion<T> q{rng.uniform(T(-1), T(1)), rng.uniform(T(-1), T(1)),
                          rng.uniform(T(-1), T(1)), rng.uniform(T(-1), T(1))};
    if (q.squared_norm() > T(0.01) && q.squared_norm() <= T(1)) {
      return q.normalized();
    }
  }
}

template <typename T>
Vec3<T> unit(int i) {
  return Vec3<T>(Vec3<T>::Unit(i));
}

template <typename T>
Mat3<T> rot_x(T a) {
  Mat3<T> r;
  r << T(1), T(0), T(0), T(0), std::cos(a), -std::sin(a), T(0), std::sin(a), std::cos(a);
  return r;
}
template <typename T>
Mat3<T> rot_y(T a) {
  Mat3<T> r;
  r << std::cos(a), T(0), std::sin(a), T(0), T(1), T(0), -std::sin(a), T(0), std::cos(a);
  return r;
}
template <typename T>
Mat3<T> rot_z(T a) {
  Mat3<T> r;
  r << std::cos(a), -std::sin(a), T(0), std::sin(a), std::cos(a), T(0), T(0), T(0), T(1);
  return r;
}

template <typename T>
void expect_mat_near(const Mat3<T>& a, const Mat3<T>& b, T tolerance) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      PT_EXPECT_NEAR(a(i, j), b(i, j), tolerance);
    }
  }
}

template <typename T>
void expect_vec_near(const Vec3<T>& a, const Vec3<T>& b, T tolerance) {
  for (int i = 0; i < 3; ++i) {
    PT_EXPECT_NEAR(a(i), b(i), tolerance);
  }
}

// Same rotation: q and -q are equal.
template <typename T>
void expect_same_rotation(const Quaternion<T>& a, const Quaternion<T>& b, T tolerance) {
  const T s = (a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z) < T(0) ? T(-1) : T(1);
  PT_EXPECT_NEAR(a.w, s * b.w, tolerance);
  PT_EXPECT_NEAR(a.x, s * b.x, tolerance);
  PT_EXPECT_NEAR(a.y, s * b.y, tolerance);
  PT_EXPECT_NEAR(a.z, s * b.z, tolerance);
}

// ---- quaternion <-> matrix ---------------------------------------------------------------

// A 90° turn about z maps x to y: R = [[0,-1,0],[1,0,0],[0,0,1]], q = (√½, 0, 0, √½).
template <typename T>
void check_matrix_hand_values() {
  const T h = std::sqrt(T(0.5));
  const Quaternion<T> q{h, T(0), T(0), h};
  Mat3<T> expected;
  expected << T(0), T(-1), T(0), T(1), T(0), T(0), T(0), T(0), T(1);
  expect_mat_near(plantar::rotation_matrix(q), expected, tol<T>());
  expect_same_rotation(plantar::quaternion_from_rotation_matrix(expected), q, tol<T>());
  // 180° about x: every Shepperd branch except the trace one.
  Mat3<T> flip_x;
  flip_x << T(1), T(0), T(0), T(0), T(-1), T(0), T(0), T(0), T(-1);
  expect_same_rotation(plantar::quaternion_from_rotation_matrix(flip_x),
                       Quaternion<T>{T(0), T(1), T(0), T(0)}, tol<T>());
  Mat3<T> flip_y;
  flip_y << T(-1), T(0), T(0), T(0), T(1), T(0), T(0), T(0), T(-1);
  expect_same_rotation(plantar::quaternion_from_rotation_matrix(flip_y),
                       Quaternion<T>{T(0), T(0), T(1), T(0)}, tol<T>());
  Mat3<T> flip_z;
  flip_z << T(-1), T(0), T(0), T(0), T(-1), T(0), T(0), T(0), T(1);
  expect_same_rotation(plantar::quaternion_from_rotation_matrix(flip_z),
                       Quaternion<T>{T(0), T(0), T(0), T(1)}, tol<T>());
}

PT_TEST(Rotations, MatrixHandValuesFloat) {
  check_matrix_hand_values<float>();
}
PT_TEST(Rotations, MatrixHandValuesDouble) {
  check_matrix_hand_values<double>();
}

// R v = q ⊗ v ⊗ q* (Quaternion::rotate, the lead's expanded form) and R -> q -> R round trip.
template <typename T>
void check_matrix_random() {
  plantar::test::XorShift32 rng(12345);
  for (int i = 0; i < samples(); ++i) {
    const Quaternion<T> q = random_unit_quaternion<T>(rng);
    const Mat3<T> r = plantar::rotation_matrix(q);
    const Vec3<T> v(rng.uniform(T(-1), T(1)), rng.uniform(T(-1), T(1)), rng.uniform(T(-1), T(1)));
    expect_vec_near<T>(r * v, q.rotate(v), tol<T>());
    PT_EXPECT_NEAR(r.determinant(), T(1), tol<T>());
    expect_same_rotation(plantar::quaternion_from_rotation_matrix(r), q, T(4) * tol<T>());
  }
}

PT_TEST(Rotations, MatrixRandomFloat) {
  check_matrix_random<float>();
}
PT_TEST(Rotations, MatrixRandomDouble) {
  check_matrix_random<double>();
}

// ---- SO(3) exp / log ------------------------------------------------------------------------

// Rodrigues: R = I + sinθ K + (1 - cosθ) K², K = skew(axis).
template <typename T>
Mat3<T> rodrigues(const Vec3<T>& axis, T angle) {
  Mat3<T> k;
  k << T(0), -axis.z(), axis.y(), axis.z(), T(0), -axis.x(), -axis.y(), axis.x(), T(0);
  return Mat3<T>::Identity() + std::sin(angle) * k + (T(1) - std::cos(angle)) * k * k;
}

template <typename T>
void check_exp_log() {
  plantar::test::XorShift32 rng(777);
  for (int i = 0; i < samples(); ++i) {
    Vec3<T> axis(rng.uniform(T(-1), T(1)), rng.uniform(T(-1), T(1)), rng.uniform(T(-1), T(1)));
    if (axis.norm() < T(0.1)) {
      continue;
    }
    axis.normalize();
    const T angle = rng.uniform(T(0), T(3.1));
    const Vec3<T> w = angle * axis;
    expect_mat_near(plantar::so3_exp(w), rodrigues(axis, angle), tol<T>());
    expect_same_rotation(plantar::quaternion_exp(w), Quaternion<T>::from_axis_angle(axis, angle),
                         tol<T>());
    expect_vec_near<T>(plantar::so3_log(plantar::so3_exp(w)), w, T(8) * tol<T>());
  }
}

PT_TEST(Rotations, ExpLogFloat) {
  check_exp_log<float>();
}
PT_TEST(Rotations, ExpLogDouble) {
  check_exp_log<double>();
}

// Near 0: exp(w) = I + skew(w) to first order; log must not divide 0 by 0. Near π: the log of
// Rx(π - δ) is (π - δ) x, and of Rx(π) is ±π x.
template <typename T>
void check_exp_log_limits() {
  const Vec3<T> tiny(T(1e-9), T(-2e-9), T(3e-9));
  const Mat3<T> e = plantar::so3_exp(tiny);
  expect_mat_near<T>(e, Mat3<T>::Identity() + plantar::skew(tiny), T(1e-15));
  expect_vec_near<T>(plantar::so3_log(e), tiny, T(1e-15));
  expect_vec_near<T>(plantar::so3_log(Mat3<T>(Mat3<T>::Identity())), Vec3<T>::Zero(), T(0));

  const T delta = T(1e-3);
  expect_vec_near<T>(plantar::so3_log(rot_x(kPi<T> - delta)), (kPi<T> - delta) * unit<T>(0),
                     sizeof(T) == sizeof(float) ? T(2e-5) : T(1e-11));
  const Vec3<T> at_pi = plantar::so3_log(rot_x(kPi<T>));
  PT_EXPECT_NEAR(std::abs(at_pi.x()), kPi<T>, T(4) * tol<T>());
  PT_EXPECT_NEAR(at_pi.y(), T(0), T(4) * tol<T>());
  PT_EXPECT_NEAR(at_pi.z(), T(0), T(4) * tol<T>());
}

PT_TEST(Rotations, ExpLogLimitsFloat) {
  check_exp_log_limits<float>();
}
PT_TEST(Rotations, ExpLogLimitsDouble) {
  check_exp_log_limits<double>();
}

// ---- roll-pitch-yaw (seed 000 Υ) -----------------------------------------------------------

// R(θ, φ, ψ) = Rz(ψ) Ry(φ) Rx(θ), built from elementary matrices; the quaternion form is the
// product of elementary quaternions.
template <typename T>
void check_rpy() {
  plantar::test::XorShift32 rng(4242);
  for (int i = 0; i < samples(); ++i) {
    const RollPitchYaw<T> e{rng.uniform(-kPi<T>, kPi<T>), rng.uniform(T(-1.5), T(1.5)),
                            rng.uniform(-kPi<T>, kPi<T>)};
    const Mat3<T> expected = rot_z(e.yaw_rad) * rot_y(e.pitch_rad) * rot_x(e.roll_rad);
    expect_mat_near(plantar::rotation_from_rpy(e), expected, tol<T>());
    const Quaternion<T> q = Quaternion<T>::from_axis_angle(unit<T>(2), e.yaw_rad) *
                            Quaternion<T>::from_axis_angle(unit<T>(1), e.pitch_rad) *
                            Quaternion<T>::from_axis_angle(unit<T>(0), e.roll_rad);
    expect_same_rotation(plantar::quaternion_from_rpy(e), q, tol<T>());
    const RollPitchYaw<T> back = plantar::rpy_from_rotation(expected);
    const T angle_tol = sizeof(T) == sizeof(float) ? T(5e-5) : T(1e-10);
    PT_EXPECT_NEAR(back.roll_rad, e.roll_rad, angle_tol);
    PT_EXPECT_NEAR(back.pitch_rad, e.pitch_rad, angle_tol);
    PT_EXPECT_NEAR(back.yaw_rad, e.yaw_rad, angle_tol);
  }
}

PT_TEST(Rotations, RollPitchYawFloat) {
  check_rpy<float>();
}
PT_TEST(Rotations, RollPitchYawDouble) {
  check_rpy<double>();
}

// Hand values: yaw 90° sends x to y; pitch 90° sends x to -z; roll 90° sends y to z. At gimbal
// lock the decomposition must still rebuild the same matrix.
template <typename T>
void check_rpy_hand_and_gimbal() {
  const T half_pi = kPi<T> / T(2);
  expect_vec_near<T>(plantar::rotation_from_rpy(RollPitchYaw<T>{T(0), T(0), half_pi}) * unit<T>(0),
                     unit<T>(1), tol<T>());
  expect_vec_near<T>(plantar::rotation_from_rpy(RollPitchYaw<T>{T(0), half_pi, T(0)}) * unit<T>(0),
                     -unit<T>(2), tol<T>());
  expect_vec_near<T>(plantar::rotation_from_rpy(RollPitchYaw<T>{half_pi, T(0), T(0)}) * unit<T>(1),
                     unit<T>(2), tol<T>());
  for (const T pitch : {half_pi, -half_pi}) {
    const Mat3<T> r = rot_z(T(0.3)) * rot_y(pitch) * rot_x(T(0.5));
    const RollPitchYaw<T> e = plantar::rpy_from_rotation(r);
    PT_EXPECT_NEAR(e.pitch_rad, pitch, T(1e-3));
    expect_mat_near(plantar::rotation_from_rpy(e), r,
                    sizeof(T) == sizeof(float) ? T(1e-3) : T(1e-7));
  }
}

PT_TEST(Rotations, RollPitchYawHandAndGimbalFloat) {
  check_rpy_hand_and_gimbal<float>();
}
PT_TEST(Rotations, RollPitchYawHandAndGimbalDouble) {
  check_rpy_hand_and_gimbal<double>();
}

// ---- plane / sagittal angle (seed 001 §IV) ---------------------------------------------------

// Pure pitch φ turns the body x axis to (cos φ, 0, -sin φ): sagittal angle -φ. A yaw ψ first
// leaves the projected axis (cos ψ cos φ, ·, -sin φ): angle atan2(-sin φ, cos ψ cos φ) with
// in-plane length sqrt(cos²ψ cos²φ + sin²φ). Yaw 90° puts the axis along the normal: invalid.
template <typename T>
void check_sagittal() {
  for (const T phi : {T(-1.2), T(-0.3), T(0), T(0.4), T(1.4)}) {
    const Quaternion<T> pitch_only = Quaternion<T>::from_axis_angle(unit<T>(1), phi);
    const plantar::PlaneAngle<T> a = plantar::sagittal_angle(pitch_only);
    PT_EXPECT_TRUE(a.valid);
    PT_EXPECT_NEAR(a.angle_rad, -phi, tol<T>());
    PT_EXPECT_NEAR(a.in_plane_norm, T(1), tol<T>());
    PT_EXPECT_NEAR(plantar::twist_angle_rad(pitch_only, unit<T>(1)), phi, tol<T>());

    const T psi = T(0.5);
    const Quaternion<T> yawed = Quaternion<T>::from_axis_angle(unit<T>(2), psi) * pitch_only;
    const plantar::PlaneAngle<T> b = plantar::sagittal_angle(yawed);
    PT_EXPECT_TRUE(b.valid);
    PT_EXPECT_NEAR(b.angle_rad, std::atan2(-std::sin(phi), std::cos(psi) * std::cos(phi)),
                   tol<T>());
    const T cc = std::cos(psi) * std::cos(phi);
    PT_EXPECT_NEAR(b.in_plane_norm, std::sqrt(cc * cc + std::sin(phi) * std::sin(phi)), tol<T>());
  }
  const plantar::PlaneAngle<T> normal =
      plantar::sagittal_angle(Quaternion<T>::from_axis_angle(unit<T>(2), kPi<T> / T(2)));
  PT_EXPECT_FALSE(normal.valid);
  PT_EXPECT_EQ(normal.angle_rad, T(0));
}

PT_TEST(Rotations, SagittalAngleFloat) {
  check_sagittal<float>();
}
PT_TEST(Rotations, SagittalAngleDouble) {
  check_sagittal<double>();
}

// Swing-twist: q = qx(α) ⊗ qy(φ) has twist exactly φ about y (the swing axis x is ⊥ y), and the
// twist of a rotation by 3 rad about y is folded into (-π, π].
template <typename T>
void check_twist() {
  const Quaternion<T> q = Quaternion<T>::from_axis_angle(unit<T>(0), T(0.4)) *
                          Quaternion<T>::from_axis_angle(unit<T>(1), T(0.7));
  PT_EXPECT_NEAR(plantar::twist_angle_rad(q, unit<T>(1)), T(0.7), tol<T>());
  const Quaternion<T> big = Quaternion<T>::from_axis_angle(unit<T>(1), T(-3.5));
  PT_EXPECT_NEAR(plantar::twist_angle_rad(big, unit<T>(1)), T(2) * kPi<T> - T(3.5),
                 T(4) * tol<T>());
  // In the plane spanned by x and z, with normal -y, plane_angle of a pure pitch equals -twist.
  const plantar::PlaneAngle<T> p = plantar::plane_angle(
      Quaternion<T>::from_axis_angle(unit<T>(1), T(0.7)), unit<T>(0), unit<T>(0), unit<T>(2));
  PT_EXPECT_NEAR(p.angle_rad, -T(0.7), tol<T>());
}

PT_TEST(Rotations, TwistFloat) {
  check_twist<float>();
}
PT_TEST(Rotations, TwistDouble) {
  check_twist<double>();
}

}  // namespace
