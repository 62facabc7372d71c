// SrbMpc's private layout of the condensed QP (shared by srb_mpc.cpp and srb_mpc_riccati.cpp).
#pragma once

#include <array>
#include <span>
#include <vector>

#include "plantar/gait/srb_mpc.hpp"

namespace plantar::gait {

inline constexpr int kRowsPerFoot = 6;  // friction pyramid (4), ZMP in the foot (2)
inline constexpr double kPi = 3.14159265358979323846;

// Where each knot's stance inputs sit in the QP's variable vector, and each stance foot's
// contact rows in A (blocks of kRowsPerFoot in knot order; the tilt rows, if any, after them).
struct SrbMpc::Layout {
  std::vector<int> offset;                // first variable of knot k
  std::vector<int> count;                 // variables of knot k (4 per stance foot)
  std::vector<std::array<int, 2>> foot;   // variable of foot f's block at knot k, -1: swing
  std::vector<std::array<int, 2>> block;  // row block of foot f at knot k, -1: swing
  int n = 0;
  int stance_blocks = 0;

  explicit Layout(std::span<const MpcKnot> knots) {
    for (const MpcKnot& k : knots) {
      offset.push_back(n);
      std::array<int, 2> f{-1, -1};
      std::array<int, 2> blk{-1, -1};
      for (std::size_t s = 0; s < 2; ++s) {
        if (k.feet[s].stance) {
          f[s] = n;
          blk[s] = stance_blocks;
          n += kSrbInputsPerFoot;
          ++stance_blocks;
        }
      }
      foot.push_back(f);
      block.push_back(blk);
      count.push_back(n - offset.back());
    }
  }
};

}  // namespace plantar::gait
