// Static linear FEM of the sole (seed 000 eq. 3-6): global stiffness, solves with prescribed
// displacements, and the condensed surface compliance
//   C_S = (K_SS - K_SI K_II^-1 K_IS)^-1,  U_I = -K_II^-1 K_IS U_S      (eq. 6)
// with S_D glued (U_D = 0, eq. 4) and no load inside (F_I = 0, eq. 5).
//
// Which nodes are S: the contact nodes (corner nodes of S_S, mesh.hpp contact_nodes). On a tet10
// mesh the midpoints of bottom edges are tied to their edge's corners (u_mid = (u_a + u_b) / 2),
// so the bottom stays piecewise flat and C_S acts on the same corner nodes as with tet4; the
// tie is applied as K_red = T^T K T before the condensation. Everything else is I.
// Dofs are node-major (u_x, u_y, u_z per node), in the sole frame, metres and newtons.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "plantar/sole/element.hpp"
#include "plantar/sole/mesh.hpp"

namespace plantar::sole {

using SparseMatrix = Eigen::SparseMatrix<double>;

// kCholmod (SuiteSparse supernodal Cholesky) is available when the build found libcholmod;
// kEigenSimplicial (Eigen's SimplicialLLT, AMD ordering) always is.
enum class SparseSolverKind { kEigenSimplicial, kCholmod };
bool cholmod_available();
SparseSolverKind default_sparse_solver();  // CHOLMOD when available

// 3N x 3N stiffness (validates the material; the mesh must have passed validate()).
SparseMatrix assemble_stiffness(const TetMesh& mesh, const IsotropicMaterial& material);

struct PrescribedSolution {
  Eigen::VectorXd displacement_m;  // all dofs
  Eigen::VectorXd reaction_N;      // K u: the forces needed at every dof (0 at free dofs)
};

// K u = f with u[fixed_dofs] = fixed_values and f = 0 on the other dofs. Throws
// FactorizationError if the free block is not positive definite.
PrescribedSolution solve_with_prescribed(const SparseMatrix& stiffness,
                                         const std::vector<int>& fixed_dofs,
                                         const Eigen::VectorXd& fixed_values,
                                         SparseSolverKind solver = default_sparse_solver());

// 64-bit FNV-1a hash of everything C_S depends on: element order, nodes, elements, S_D and S_S,
// E and nu (the cache key).
std::uint64_t condensation_key(const TetMesh& mesh, const IsotropicMaterial& material);

// A cheap-to-copy handle: copies share the mesh, the matrices and the lazy recovery.
class CondensedSole {
 public:
  // Validates the mesh and the material, assembles, condenses. Throws MeshError,
  // MaterialError, FactorizationError (singular K_II, or K_S worse conditioned than
  // max_condition).
  static CondensedSole compute(const TetMesh& mesh, const IsotropicMaterial& material,
                               SparseSolverKind solver = default_sparse_solver(),
                               double max_condition = 1e13);

  // From stored matrices (the cache): checks sizes, symmetry and finiteness.
  static CondensedSole from_matrices(const TetMesh& mesh, const IsotropicMaterial& material,
                                     Eigen::MatrixXd compliance, Eigen::MatrixXd stiffness);

  const TetMesh& mesh() const { return *mesh_; }
  const IsotropicMaterial& material() const { return material_; }
  const std::vector<int>& contact_nodes() const { return contact_nodes_; }
  std::size_t contact_count() const { return contact_nodes_.size(); }
  // C_S (3m x 3m, m/N) and K_S = C_S^-1 (N/m), contact-node-major, sole frame.
  const Eigen::MatrixXd& compliance() const { return matrices_->compliance; }
  const Eigen::MatrixXd& surface_stiffness() const { return matrices_->stiffness; }
  std::uint64_t key() const { return key_; }

  // Displacements of every node (sole frame) under contact forces f_S (3m, sole frame): U_S =
  // C_S f_S, U_I = -K_II^-1 K_IS U_S, tied midpoints, U_D = 0. The first call factors K_II.
  std::vector<Eigen::Vector3d> displacements(const Eigen::VectorXd& contact_forces_N) const;

 private:
  struct Recovery;
  struct LazyRecovery;
  CondensedSole() = default;
  static CondensedSole empty(const TetMesh& mesh, const IsotropicMaterial& material,
                             SparseSolverKind solver);
  static std::shared_ptr<const Recovery> build_recovery(const TetMesh& mesh,
                                                        const IsotropicMaterial& material,
                                                        SparseSolverKind solver);

  std::shared_ptr<const TetMesh> mesh_;
  IsotropicMaterial material_;
  std::vector<int> contact_nodes_;
  struct Matrices {
    Eigen::MatrixXd compliance;
    Eigen::MatrixXd stiffness;
  };
  std::shared_ptr<const Matrices> matrices_;  // shared: copies of a sole are cheap handles
  std::uint64_t key_ = 0;
  SparseSolverKind solver_ = SparseSolverKind::kEigenSimplicial;
  std::shared_ptr<LazyRecovery> lazy_;  // K_II factor for displacements(), built on first use
};

}  // namespace plantar::sole
