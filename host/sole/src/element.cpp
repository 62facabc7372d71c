#include "plantar/sole/element.hpp"

#include <cmath>
#include <string>

#include <Eigen/LU>

#include "plantar/sole/errors.hpp"

namespace plantar::sole {

void validate(const IsotropicMaterial& m) {
  if (!std::isfinite(m.young_modulus_Pa) || !(m.young_modulus_Pa > 0)) {
    throw MaterialError("Young's modulus must be finite and > 0 Pa, got " +
                        std::to_string(m.young_modulus_Pa));
  }
  if (!std::isfinite(m.poisson_ratio) || !(m.poisson_ratio > -1.0) || !(m.poisson_ratio < 0.5)) {
    throw MaterialError("Poisson's ratio must lie in (-1, 0.5), got " +
                        std::to_string(m.poisson_ratio) +
                        " (0.5 is incompressible: no displacement solution)");
  }
}

Eigen::Matrix<double, 6, 6> elasticity_matrix(const IsotropicMaterial& m) {
  validate(m);
  const double e = m.young_modulus_Pa;
  const double nu = m.poisson_ratio;
  const double lambda = e * nu / ((1 + nu) * (1 - 2 * nu));
  const double mu = e / (2 * (1 + nu));
  Eigen::Matrix<double, 6, 6> d = Eigen::Matrix<double, 6, 6>::Zero();
  d.topLeftCorner<3, 3>().setConstant(lambda);
  d.topLeftCorner<3, 3>().diagonal().array() += 2 * mu;
  d.bottomRightCorner<3, 3>().diagonal().setConstant(mu);
  return d;
}

double confined_modulus_Pa(const IsotropicMaterial& m) {
  validate(m);
  const double nu = m.poisson_ratio;
  return m.young_modulus_Pa * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
}

const std::array<QuadraturePoint, 4>& tet_quadrature_degree2() {
  // a = (5 + 3 sqrt 5) / 20, b = (5 - sqrt 5) / 20.
  static const std::array<QuadraturePoint, 4> rule = [] {
    const double a = (5.0 + 3.0 * std::sqrt(5.0)) / 20.0;
    const double b = (5.0 - std::sqrt(5.0)) / 20.0;
    const double w = 1.0 / 24.0;
    return std::array<QuadraturePoint, 4>{{{Eigen::Vector3d(b, b, b), w},
                                           {Eigen::Vector3d(a, b, b), w},
                                           {Eigen::Vector3d(b, a, b), w},
                                           {Eigen::Vector3d(b, b, a), w}}};
  }();
  return rule;
}

namespace {

// d L_i / d xi (rows i = 0..3).
Eigen::Matrix<double, 4, 3> barycentric_gradients() {
  Eigen::Matrix<double, 4, 3> g;
  g << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return g;
}

}  // namespace

Eigen::MatrixXd reference_gradients(ElementOrder order, const Eigen::Vector3d& xi) {
  const Eigen::Matrix<double, 4, 3> dl = barycentric_gradients();
  if (order == ElementOrder::kLinear) {
    return dl;
  }
  const std::array<double, 4> l{1.0 - xi.sum(), xi(0), xi(1), xi(2)};
  Eigen::MatrixXd g(10, 3);
  for (int i = 0; i < 4; ++i) {
    g.row(i) = (4.0 * l[i] - 1.0) * dl.row(i);
  }
  for (int k = 0; k < 6; ++k) {
    const int i = kTet10Edges[k][0];
    const int j = kTet10Edges[k][1];
    g.row(4 + k) = 4.0 * (l[j] * dl.row(i) + l[i] * dl.row(j));
  }
  return g;
}

namespace {

Eigen::Matrix3d jacobian(const TetMesh& mesh, std::size_t e, const Eigen::MatrixXd& dn_dxi) {
  const auto nodes = mesh.element(e);
  Eigen::Matrix3d j = Eigen::Matrix3d::Zero();  // J(r, c) = d x_r / d xi_c
  for (std::size_t a = 0; a < nodes.size(); ++a) {
    j +=
        mesh.nodes_m[static_cast<std::size_t>(nodes[a])] * dn_dxi.row(static_cast<Eigen::Index>(a));
  }
  return j;
}

// Fixed-size kernel: N nodes, K_e = sum_q w_q det J B^T D B.
template <int N>
Eigen::MatrixXd stiffness_kernel(const TetMesh& mesh, std::size_t e,
                                 const Eigen::Matrix<double, 6, 6>& d) {
  Eigen::Matrix<double, 3, N> x;
  const auto nodes = mesh.element(e);
  for (int a = 0; a < N; ++a) {
    x.col(a) = mesh.nodes_m[static_cast<std::size_t>(nodes[a])];
  }
  Eigen::Matrix<double, 3 * N, 3 * N> k = Eigen::Matrix<double, 3 * N, 3 * N>::Zero();
  Eigen::Matrix<double, 6, 3 * N> b = Eigen::Matrix<double, 6, 3 * N>::Zero();
  const auto accumulate = [&](const Eigen::Vector3d& xi, double weight) {
    const Eigen::Matrix<double, N, 3> dn_dxi =
        reference_gradients(N == 4 ? ElementOrder::kLinear : ElementOrder::kQuadratic, xi);
    const Eigen::Matrix3d j = x * dn_dxi;  // d x / d xi
    // Physical gradients: dN/dx = dN/dxi J^-1 (rows: nodes).
    const Eigen::Matrix<double, N, 3> g = dn_dxi * j.inverse();
    for (int a = 0; a < N; ++a) {
      const double gx = g(a, 0), gy = g(a, 1), gz = g(a, 2);
      b(0, 3 * a) = gx;
      b(1, 3 * a + 1) = gy;
      b(2, 3 * a + 2) = gz;
      b(3, 3 * a + 1) = gz;
      b(3, 3 * a + 2) = gy;
      b(4, 3 * a) = gz;
      b(4, 3 * a + 2) = gx;
      b(5, 3 * a) = gy;
      b(5, 3 * a + 1) = gx;
    }
    const Eigen::Matrix<double, 6, 3 * N> db = d * b;
    k.noalias() += (weight * j.determinant()) * (b.transpose() * db);
  };
  if constexpr (N == 4) {
    accumulate(Eigen::Vector3d(0.25, 0.25, 0.25), 1.0 / 6.0);  // B is constant
  } else {
    for (const auto& q : tet_quadrature_degree2()) {
      accumulate(q.xi, q.weight);
    }
  }
  return k;
}

}  // namespace

double jacobian_determinant(const TetMesh& mesh, std::size_t e, const Eigen::Vector3d& xi) {
  return jacobian(mesh, e, reference_gradients(mesh.order, xi)).determinant();
}

Eigen::MatrixXd element_stiffness(const TetMesh& mesh, std::size_t e,
                                  const Eigen::Matrix<double, 6, 6>& d) {
  return mesh.order == ElementOrder::kLinear ? stiffness_kernel<4>(mesh, e, d)
                                             : stiffness_kernel<10>(mesh, e, d);
}

}  // namespace plantar::sole
