// Quaternion basics against hand-derived values; runs on the host and on both MCUs.
#include <cmath>
#include <limits>

#include "plantar/common/quaternion.hpp"
#include "plantar_test.hpp"

namespace {

using plantar::Quaternion;

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

template <typename T>
constexpr T tolerance() {
  return sizeof(T) == sizeof(float) ? T(2e-6) : T(1e-14);
}

template <typename T>
void expect_quat_near(const Quaternion<T>& q, T w, T x, T y, T z) {
  PT_EXPECT_NEAR(q.w, w, tolerance<T>());
  PT_EXPECT_NEAR(q.x, x, tolerance<T>());
  PT_EXPECT_NEAR(q.y, y, tolerance<T>());
  PT_EXPECT_NEAR(q.z, z, tolerance<T>());
}

// i ⊗ j = k, j ⊗ k = i, k ⊗ i = j, j ⊗ i = −k, i ⊗ i = −1 (Hamilton's rules).
template <typename T>
void check_unit_products() {
  const Quaternion<T> i{T(0), T(1), T(0), T(0)};
  const Quaternion<T> j{T(0), T(0), T(1), T(0)};
  const Quaternion<T> k{T(0), T(0), T(0), T(1)};
  expect_quat_near(i * j, T(0), T(0), T(0), T(1));
  expect_quat_near(j * k, T(0), T(1), T(0), T(0));
  expect_quat_near(k * i, T(0), T(0), T(1), T(0));
  expect_quat_near(j * i, T(0), T(0), T(0), T(-1));
  expect_quat_near(i * i, T(-1), T(0), T(0), T(0));
}

// (1 + 2i + 3j + 4k)(5 + 6i + 7j + 8k) = −60 + 12i + 30j + 24k, expanded by hand.
template <typename T>
void check_general_product() {
  const Quaternion<T> a{T(1), T(2), T(3), T(4)};
  const Quaternion<T> b{T(5), T(6), T(7), T(8)};
  expect_quat_near(a * b, T(-60), T(12), T(30), T(24));
  // q ⊗ q* = |q|² = 30.
  expect_quat_near(a * a.conjugate(), T(30), T(0), T(0), T(0));
}

template <typename T>
void check_normalisation() {
  const Quaternion<T> q = Quaternion<T>{T(1), T(2), T(3), T(4)}.normalized();
  const T inv_norm = T(1) / std::sqrt(T(30));
  expect_quat_near(q, inv_norm, T(2) * inv_norm, T(3) * inv_norm, T(4) * inv_norm);
  PT_EXPECT_NEAR(q.norm(), T(1), tolerance<T>());
  // A zero or non-finite quaternion normalises to the identity instead of NaN.
  expect_quat_near(Quaternion<T>{T(0), T(0), T(0), T(0)}.normalized(), T(1), T(0), T(0), T(0));
  const T nan = std::numeric_limits<T>::quiet_NaN();
  expect_quat_near(Quaternion<T>{nan, T(0), T(0), T(0)}.normalized(), T(1), T(0), T(0), T(0));
}

// 90° about z maps x to y; 120° about (1,1,1)/√3 permutes the axes x -> y -> z -> x.
template <typename T>
void check_rotation_of_vectors() {
  const T half_pi = T(1.5707963267948966);
  const Quaternion<T> qz = Quaternion<T>::from_axis_angle(Vec3<T>(T(0), T(0), T(1)), half_pi);
  expect_quat_near(qz, std::sqrt(T(0.5)), T(0), T(0), std::sqrt(T(0.5)));
  const Vec3<T> y = qz.rotate(Vec3<T>(T(1), T(0), T(0)));
  PT_EXPECT_NEAR(y.x(), T(0), tolerance<T>());
  PT_EXPECT_NEAR(y.y(), T(1), tolerance<T>());
  PT_EXPECT_NEAR(y.z(), T(0), tolerance<T>());

  const Vec3<T> diagonal = Vec3<T>(T(1), T(1), T(1)) / std::sqrt(T(3));
  const Quaternion<T> q3 = Quaternion<T>::from_axis_angle(diagonal, T(2.0943951023931957));
  const Vec3<T> z = q3.rotate(Vec3<T>(T(0), T(1), T(0)));
  PT_EXPECT_NEAR(z.x(), T(0), 4 * tolerance<T>());
  PT_EXPECT_NEAR(z.y(), T(0), 4 * tolerance<T>());
  PT_EXPECT_NEAR(z.z(), T(1), 4 * tolerance<T>());
}

// rotate() must equal the defining sandwich product q ⊗ (0, v) ⊗ q*.
template <typename T>
void check_rotate_matches_sandwich() {
  const Quaternion<T> q = Quaternion<T>{T(0.3), T(-0.5), T(0.7), T(0.1)}.normalized();
  const Vec3<T> v(T(0.4), T(-1.2), T(2.5));
  const Quaternion<T> sandwich = q * Quaternion<T>{T(0), v.x(), v.y(), v.z()} * q.conjugate();
  const Vec3<T> r = q.rotate(v);
  PT_EXPECT_NEAR(sandwich.w, T(0), 4 * tolerance<T>());
  PT_EXPECT_NEAR(r.x(), sandwich.x, 4 * tolerance<T>());
  PT_EXPECT_NEAR(r.y(), sandwich.y, 4 * tolerance<T>());
  PT_EXPECT_NEAR(r.z(), sandwich.z, 4 * tolerance<T>());
  PT_EXPECT_NEAR(r.norm(), v.norm(), 8 * tolerance<T>());
}

}  // namespace

PT_TEST(Quaternion, UnitProductsFollowHamilton) {
  check_unit_products<float>();
  check_unit_products<double>();
}

PT_TEST(Quaternion, GeneralProductAndConjugate) {
  check_general_product<float>();
  check_general_product<double>();
}

PT_TEST(Quaternion, NormalisationAndDegenerateInput) {
  check_normalisation<float>();
  check_normalisation<double>();
}

PT_TEST(Quaternion, RotatesVectorsAsHandDerived) {
  check_rotation_of_vectors<float>();
  check_rotation_of_vectors<double>();
}

PT_TEST(Quaternion, RotateEqualsSandwichProduct) {
  check_rotate_matches_sandwich<float>();
  check_rotate_matches_sandwich<double>();
}
