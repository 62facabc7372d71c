// The SoftFoot's quasi-static equations A(Θ) f = b(Θ) (seed 001 §III-C/D, eq. 1-10) in this
// project's reduced form: one force and one moment balance per rigid body (12 bodies, 36 rows),
// under the paper's hypotheses
//   H-1: frictionless contacts: each pad's contact force is vertical (1 unknown per pad);
//   H-2: adjacent phalanges exchange a pure force at their rolling contact point (2 unknowns per
//        Rolamite pair; the ligaments' torque is known from the posture). This is the paper's
//        virtual-link formulation with each virtual link eliminated: its two pin forces and its
//        gear torque reduce to the force at the contact point;
//   H-3: the toe touches with its tip pad; heel and metacarpus at their pads' centres.
// The unknowns (36): the 9 pad forces (heel, f1..f6, metacarpus, toe tip), the tendon tension T,
// the load W (unknown: the foot weighs it), the guide's horizontal force on the ankle, the 3 pin
// forces and the 9 pair forces (force on the body nearer the toe, from the other). b holds the
// spring torques (pins, ligaments, leg). With every external force vertical the 12 horizontal
// balances sum to "guide force = 0": one row is redundant, and the guide's unknown (always 0 in
// the solution) is what keeps the system square without dropping a row.
// Row k of body b: 3b = Σ Fx, 3b + 1 = Σ Fy, 3b + 2 = Σ M about the body's reference point
// divided by a length scale, so that every row is in newtons (conditioning is then meaningful).
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "plantar/common/softfoot_model.hpp"

namespace plantar::softfoot {

inline constexpr int kUnknownCount = 36;
inline constexpr int kTendonUnknown = kPadCount;  // 9
inline constexpr int kLoadUnknown = kTendonUnknown + 1;
inline constexpr int kGuideUnknown = kLoadUnknown + 1;
inline constexpr int kFirstPinUnknown = kGuideUnknown + 1;                  // x, y per pin
inline constexpr int kFirstPairUnknown = kFirstPinUnknown + 2 * kPinCount;  // x, y per pair
static_assert(kFirstPairUnknown + 2 * kPairCount == kUnknownCount);
static_assert(3 * kBodyCount == kUnknownCount, "the system is square");

using StaticsMatrix = Eigen::Matrix<double, kUnknownCount, kUnknownCount>;
using StaticsVector = Eigen::Matrix<double, kUnknownCount, 1>;

struct StaticsSystem {
  StaticsMatrix a;
  StaticsVector b;
};

// Each body's moment reference: the mean of its design points (pins, rolling centres, pads,
// eyelets), which keeps the levers short.
std::array<Vec2, kBodyCount> moment_references(const SoftFootModel& model);

// Fills A and b at the posture (poses must satisfy the joints: poses_from_angles of refined
// angles). `references` from moment_references(); `length_scale_m` divides the moment rows.
void assemble_statics(const SoftFootModel& model, const Poses& poses,
                      const std::array<Vec2, kBodyCount>& references, double length_scale_m,
                      StaticsSystem& out);

// LU with partial pivoting of the 36 x 36 system that skips the zeros of the pivot row and of
// the multipliers (A has ~150 non-zeros of 1296, L and U ~200: several times faster than a dense
// LU here); the factors are then kept row-compressed for the triangular solves. The reciprocal
// 1-norm condition number comes from Hager's estimator (LAPACK xLACON's iteration: a few solves
// with A and Aᵀ).
class StaticsLu {
 public:
  // Factorises a; false if a pivot is exactly zero or non-finite (rcond() is then 0).
  bool factor(const StaticsMatrix& a);
  StaticsVector solve(const StaticsVector& b) const;
  StaticsVector solve_transposed(const StaticsVector& b) const;  // Aᵀ x = b
  double rcond() const { return rcond_; }

 private:
  using RowMajor = Eigen::Matrix<double, kUnknownCount, kUnknownCount, Eigen::RowMajor>;
  struct Compressed {  // rows of a triangular factor: entries start[i] .. start[i + 1] - 1
    std::array<int, kUnknownCount + 1> start{};
    static constexpr std::size_t kCapacity = std::size_t{kUnknownCount} * kUnknownCount;
    std::array<int, kCapacity> column{};
    std::array<double, kCapacity> value{};
  };
  void compress();
  double estimate_inverse_norm1() const;

  RowMajor lu_;                            // L (unit, below) and U (on and above the diagonal)
  std::array<int, kUnknownCount> perm_{};  // row i of PA is row perm_[i] of A
  Compressed lower_, upper_;               // strict L; U without its diagonal
  std::array<double, kUnknownCount> inv_diagonal_{};
  double rcond_ = 0;
};

}  // namespace plantar::softfoot
