// Shared by the sole tests: meshes with the boundary nodes, prescribed-displacement helpers.
#pragma once

#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "plantar/sole/fem.hpp"
#include "plantar/sole/mesh.hpp"

namespace plantar::sole::test {

// Index of component c of node (or contact) n in a node-major 3-per-node vector.
template <typename Int>
Eigen::Index dof(Int n, int c = 0) {
  return 3 * static_cast<Eigen::Index>(n) + c;
}

inline std::vector<int> boundary_nodes(const TetMesh& m) {
  std::vector<int> out;
  for (const auto& f : boundary_faces(m)) {
    out.insert(out.end(), f.corners.begin(), f.corners.end());
    for (const int n : f.midpoints) {
      if (n >= 0) {
        out.push_back(n);
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Prescribes u(node) = field(node position) on `nodes`, the rest free and unloaded.
template <typename Field>
PrescribedSolution prescribe(const SparseMatrix& k, const TetMesh& m, const std::vector<int>& nodes,
                             const Field& field) {
  std::vector<int> dofs;
  Eigen::VectorXd values(3 * static_cast<Eigen::Index>(nodes.size()));
  for (std::size_t k_node = 0; k_node < nodes.size(); ++k_node) {
    const Eigen::Vector3d u = field(m.nodes_m[static_cast<std::size_t>(nodes[k_node])]);
    for (int c = 0; c < 3; ++c) {
      dofs.push_back(3 * nodes[k_node] + c);
      values(3 * static_cast<Eigen::Index>(k_node) + c) = u(c);
    }
  }
  return solve_with_prescribed(k, dofs, values);
}

// Force needed to press the bottom of a glued sole up by d (bonded to a rigid plate: the bottom
// nodes move (0, 0, d), the top stays), divided by d: the bonded compression stiffness [N/m].
inline double bonded_compression_stiffness(const TetMesh& m, const IsotropicMaterial& material) {
  const SparseMatrix k = assemble_stiffness(m, material);
  std::vector<int> held = m.top_nodes;
  held.insert(held.end(), m.bottom_nodes.begin(), m.bottom_nodes.end());
  const double d = 1e-4;
  const auto s = prescribe(k, m, held, [&](const Eigen::Vector3d& p) {
    return p.z() > 0 ? Eigen::Vector3d::Zero().eval() : Eigen::Vector3d(0, 0, d);
  });
  double force = 0;
  for (const int n : m.bottom_nodes) {
    force += s.reaction_N(3 * n + 2);
  }
  return force / d;
}

// The default sole of config/sole.toml's two materials (the seed's Table I), condensed once per
// test program.
inline const CondensedSole& foam_sole() {
  static const CondensedSole sole =
      CondensedSole::compute(make_box_mesh({}), IsotropicMaterial{0.24e6, 0.31});
  return sole;
}

inline const CondensedSole& pvc_sole() {
  static const CondensedSole sole =
      CondensedSole::compute(to_quadratic(make_box_mesh({})), IsotropicMaterial{7e6, 0.48});
  return sole;
}

}  // namespace plantar::sole::test
