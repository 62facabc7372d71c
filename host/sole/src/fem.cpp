#include "plantar/sole/fem.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>

#include "plantar/sole/errors.hpp"
#include "spd_factor.hpp"

namespace plantar::sole {
namespace {

using Triplet = Eigen::Triplet<double>;

// Selection matrix picking `dofs` (rows of the result) out of `total` dofs.
SparseMatrix selection(const std::vector<int>& dofs, Eigen::Index total) {
  std::vector<Triplet> t;
  t.reserve(dofs.size());
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    t.emplace_back(static_cast<int>(k), dofs[k], 1.0);
  }
  SparseMatrix p(static_cast<Eigen::Index>(dofs.size()), total);
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

// Nodes of the reduced problem: I first, then S; D fixed, tied midpoints follow S.
struct Partition {
  std::vector<int> interior;
  std::vector<int> contact;
  std::vector<BottomMidpoint> tied;
  std::vector<int> reduced;  // node -> reduced node index, -1 for D and tied nodes

  int interior_dofs() const { return 3 * static_cast<int>(interior.size()); }
  int contact_dofs() const { return 3 * static_cast<int>(contact.size()); }
};

Partition partition(const TetMesh& mesh) {
  Partition p;
  p.contact = contact_nodes(mesh);
  p.tied = bottom_midpoints(mesh);
  std::vector<char> kind(mesh.nodes_m.size(), 'I');
  for (const int n : mesh.top_nodes) {
    kind[static_cast<std::size_t>(n)] = 'D';
  }
  for (const int n : p.contact) {
    kind[static_cast<std::size_t>(n)] = 'S';
  }
  for (const auto& m : p.tied) {
    kind[static_cast<std::size_t>(m.node)] = 'M';
  }
  for (std::size_t n = 0; n < kind.size(); ++n) {
    if (kind[n] == 'I') {
      p.interior.push_back(static_cast<int>(n));
    }
  }
  p.reduced.assign(mesh.nodes_m.size(), -1);
  int r = 0;
  for (const int n : p.interior) {
    p.reduced[static_cast<std::size_t>(n)] = r++;
  }
  for (const int n : p.contact) {
    p.reduced[static_cast<std::size_t>(n)] = r++;
  }
  return p;
}

// u_full = T u_reduced: identity on I and S, halves of the edge corners on tied midpoints,
// zero rows on S_D.
SparseMatrix tie_matrix(const Partition& p, std::size_t node_count) {
  std::vector<Triplet> t;
  for (std::size_t n = 0; n < node_count; ++n) {
    const int r = p.reduced[n];
    if (r < 0) {
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      t.emplace_back(3 * static_cast<int>(n) + c, 3 * r + c, 1.0);
    }
  }
  for (const auto& m : p.tied) {
    for (const int corner : m.corners) {
      const int r = p.reduced[static_cast<std::size_t>(corner)];
      for (int c = 0; c < 3; ++c) {
        t.emplace_back(3 * m.node + c, 3 * r + c, 0.5);
      }
    }
  }
  SparseMatrix tm(3 * static_cast<Eigen::Index>(node_count), p.interior_dofs() + p.contact_dofs());
  tm.setFromTriplets(t.begin(), t.end());
  return tm;
}

class Fnv1a {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h_ = (h_ ^ b[k]) * 1099511628211ull;
    }
  }
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  template <typename T>
  void range(const std::vector<T>& v) {
    value(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  std::uint64_t digest() const { return h_; }

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

void require_symmetric_finite(const Eigen::MatrixXd& m, Eigen::Index n, const char* what) {
  if (m.rows() != n || m.cols() != n || !m.allFinite()) {
    throw FactorizationError(std::string(what) + ": wrong size or non-finite entries");
  }
  const double asym = (m - m.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-9 * m.cwiseAbs().maxCoeff()) {
    throw FactorizationError(std::string(what) + ": not symmetric");
  }
}

}  // namespace

SparseMatrix assemble_stiffness(const TetMesh& mesh, const IsotropicMaterial& material) {
  const Eigen::Matrix<double, 6, 6> d = elasticity_matrix(material);
  const int n = mesh.element_nodes();
  std::vector<Triplet> t;
  t.reserve(mesh.element_count() * static_cast<std::size_t>(9 * n * n));
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const Eigen::MatrixXd ke = element_stiffness(mesh, e, d);
    const auto nodes = mesh.element(e);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) {
            t.emplace_back(3 * nodes[static_cast<std::size_t>(a)] + i,
                           3 * nodes[static_cast<std::size_t>(b)] + j, ke(3 * a + i, 3 * b + j));
          }
        }
      }
    }
  }
  const auto dofs = 3 * static_cast<Eigen::Index>(mesh.nodes_m.size());
  SparseMatrix k(dofs, dofs);
  k.setFromTriplets(t.begin(), t.end());
  return k;
}

PrescribedSolution solve_with_prescribed(const SparseMatrix& k, const std::vector<int>& fixed,
                                         const Eigen::VectorXd& values, SparseSolverKind solver) {
  if (static_cast<Eigen::Index>(fixed.size()) != values.size() || !values.allFinite()) {
    throw FactorizationError("prescribed displacements: sizes differ or values are not finite");
  }
  std::vector<char> is_fixed(static_cast<std::size_t>(k.rows()), 0);
  for (const int dof : fixed) {
    is_fixed[static_cast<std::size_t>(dof)] = 1;
  }
  std::vector<int> free;
  for (int dof = 0; dof < k.rows(); ++dof) {
    if (is_fixed[static_cast<std::size_t>(dof)] == 0) {
      free.push_back(dof);
    }
  }
  const SparseMatrix pf = selection(free, k.rows());
  const SparseMatrix pp = selection(fixed, k.rows());
  const SparseMatrix k_ff = pf * k * pf.transpose();
  const SparseMatrix k_fp = pf * k * pp.transpose();
  const SpdFactor factor(k_ff, solver, "the stiffness of the free dofs");
  PrescribedSolution out;
  out.displacement_m = pp.transpose() * values;
  const Eigen::VectorXd rhs = -(k_fp * values);
  out.displacement_m += pf.transpose() * factor.solve(rhs);
  out.reaction_N = k * out.displacement_m;
  return out;
}

std::uint64_t condensation_key(const TetMesh& mesh, const IsotropicMaterial& material) {
  Fnv1a h;
  const char tag[] = "plantar-sole-condensation-v1";
  h.bytes(tag, sizeof tag);
  h.value(static_cast<int>(mesh.order));
  h.value(mesh.nodes_m.size());
  for (const auto& p : mesh.nodes_m) {
    h.bytes(p.data(), 3 * sizeof(double));
  }
  h.range(mesh.connectivity);
  h.range(mesh.top_nodes);
  h.range(mesh.bottom_nodes);
  h.value(material.young_modulus_Pa);
  h.value(material.poisson_ratio);
  return h.digest();
}

struct CondensedSole::Recovery {
  Partition partition;
  SparseMatrix tie;
  SparseMatrix k_is;
  SparseMatrix k_ss;
  std::unique_ptr<SpdFactor> k_ii;  // null when there is no interior node
};

struct CondensedSole::LazyRecovery {
  std::once_flag once;
  std::shared_ptr<const Recovery> recovery;
};

std::shared_ptr<const CondensedSole::Recovery> CondensedSole::build_recovery(
    const TetMesh& mesh, const IsotropicMaterial& material, SparseSolverKind solver) {
  auto rec = std::make_shared<Recovery>();
  rec->partition = partition(mesh);
  const Partition& p = rec->partition;
  rec->tie = tie_matrix(p, mesh.nodes_m.size());
  const SparseMatrix k_red = rec->tie.transpose() * assemble_stiffness(mesh, material) * rec->tie;
  const int ni = p.interior_dofs();
  const int ns = p.contact_dofs();
  rec->k_is = k_red.topRightCorner(ni, ns);
  rec->k_ss = k_red.bottomRightCorner(ns, ns);
  if (ni > 0) {
    rec->k_ii = std::make_unique<SpdFactor>(SparseMatrix(k_red.topLeftCorner(ni, ni)), solver,
                                            "K_II (interior stiffness)");
  }
  return rec;
}

CondensedSole CondensedSole::compute(const TetMesh& mesh, const IsotropicMaterial& material,
                                     SparseSolverKind solver, double max_condition) {
  CondensedSole out = empty(mesh, material, solver);
  const auto rec = build_recovery(mesh, material, solver);
  const Partition& p = rec->partition;
  const int ns = p.contact_dofs();
  // K_S = K_SS - K_SI K_II^-1 K_IS, a block of columns at a time (bounded memory).
  Eigen::MatrixXd k_s = Eigen::MatrixXd(rec->k_ss);
  if (rec->k_ii) {
    const SparseMatrix k_si = rec->k_is.transpose();
    constexpr int kBlock = 96;
    for (int c0 = 0; c0 < ns; c0 += kBlock) {
      const int w = std::min(kBlock, ns - c0);
      const Eigen::MatrixXd x = rec->k_ii->solve(Eigen::MatrixXd(rec->k_is.middleCols(c0, w)));
      k_s.middleCols(c0, w) -= k_si * x;
    }
  }
  k_s = 0.5 * (k_s + k_s.transpose()).eval();
  const Eigen::LLT<Eigen::MatrixXd> llt(k_s);
  if (llt.info() != Eigen::Success) {
    throw FactorizationError("K_S (condensed surface stiffness) is not positive definite");
  }
  const double condition = 1.0 / llt.rcond();
  if (!(condition <= max_condition)) {
    std::ostringstream s;
    s << "K_S is too badly conditioned to invert (estimated condition " << condition << " > "
      << max_condition << ")";
    throw FactorizationError(s.str());
  }
  Eigen::MatrixXd c_s = llt.solve(Eigen::MatrixXd::Identity(ns, ns));
  c_s = 0.5 * (c_s + c_s.transpose()).eval();
  out.matrices_ = std::make_shared<const Matrices>(Matrices{std::move(c_s), std::move(k_s)});
  std::call_once(out.lazy_->once, [&] { out.lazy_->recovery = rec; });
  return out;
}

CondensedSole CondensedSole::empty(const TetMesh& mesh, const IsotropicMaterial& material,
                                   SparseSolverKind solver) {
  validate(mesh);
  validate(material);
  CondensedSole out;
  out.mesh_ = std::make_shared<const TetMesh>(mesh);
  out.material_ = material;
  out.solver_ = solver;
  out.key_ = condensation_key(mesh, material);
  out.contact_nodes_ = sole::contact_nodes(mesh);
  out.lazy_ = std::make_shared<LazyRecovery>();
  return out;
}

CondensedSole CondensedSole::from_matrices(const TetMesh& mesh, const IsotropicMaterial& material,
                                           Eigen::MatrixXd compliance, Eigen::MatrixXd stiffness) {
  CondensedSole out = empty(mesh, material, default_sparse_solver());
  const auto n = 3 * static_cast<Eigen::Index>(out.contact_nodes_.size());
  require_symmetric_finite(compliance, n, "stored C_S");
  require_symmetric_finite(stiffness, n, "stored K_S");
  out.matrices_ =
      std::make_shared<const Matrices>(Matrices{std::move(compliance), std::move(stiffness)});
  return out;
}

std::vector<Eigen::Vector3d> CondensedSole::displacements(const Eigen::VectorXd& forces) const {
  if (forces.size() != compliance().rows() || !forces.allFinite()) {
    throw SoleError("displacements: need " + std::to_string(compliance().rows()) +
                    " finite contact forces");
  }
  std::call_once(lazy_->once,
                 [&] { lazy_->recovery = build_recovery(*mesh_, material_, solver_); });
  const auto& rec = lazy_->recovery;
  const Partition& p = rec->partition;
  const Eigen::VectorXd u_s = compliance() * forces;
  Eigen::VectorXd reduced(p.interior_dofs() + p.contact_dofs());
  reduced.tail(p.contact_dofs()) = u_s;
  if (p.interior_dofs() > 0) {
    reduced.head(p.interior_dofs()) = -rec->k_ii->solve(rec->k_is * u_s);
  }
  const Eigen::VectorXd full = rec->tie * reduced;
  std::vector<Eigen::Vector3d> out(mesh_->nodes_m.size());
  for (std::size_t n = 0; n < out.size(); ++n) {
    out[n] = full.segment<3>(3 * static_cast<Eigen::Index>(n));
  }
  return out;
}

}  // namespace plantar::sole
