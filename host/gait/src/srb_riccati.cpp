#include "plantar/gait/srb_riccati.hpp"

#include <Eigen/QR>

namespace plantar::gait {

namespace {

using Square8 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
using Rows8x13 = Eigen::Matrix<double, Eigen::Dynamic, kSrbStates, 0, 8, kSrbStates>;

// The stage's inputs u = u_p + Z v with N^T u_p = b and N^T Z = 0 (N: the active normals as
// columns). False when they are not independent (more than the inputs, or rank-deficient).
bool parametrise(const StageActive& act, Eigen::Index nu, SrbInputs& u_p, Square8& z) {
  const Eigen::Index na = act.normals.cols();
  if (na == 0) {
    u_p.setZero(nu);
    z.setIdentity(nu, nu);
    return true;
  }
  if (na > nu) {
    return false;
  }
  const Eigen::HouseholderQR<Square8> qr(act.normals);
  const Square8 q = qr.householderQ() * Square8::Identity(nu, nu);
  const auto r = qr.matrixQR().topLeftCorner(na, na).triangularView<Eigen::Upper>();
  const double scale = qr.matrixQR().diagonal().cwiseAbs().maxCoeff();
  if (!(qr.matrixQR().diagonal().head(na).cwiseAbs().minCoeff() > 1e-10 * scale)) {
    return false;
  }
  // N = Q1 R1: N^T u = R1^T Q1^T u = b  =>  u_p = Q1 R1^-T b (the least-norm solution).
  const SrbInputs w = r.transpose().solve(act.rhs);
  u_p = q.leftCols(na) * w;
  z = q.rightCols(nu - na);
  return true;
}

}  // namespace

bool SrbRiccati::solve(const SrbState<double>& x0, const SrbHorizon& hz,
                       std::span<const StageActive> active) {
  const std::size_t steps = hz.a.size();
  stages_.resize(steps);
  u_.resize(steps);
  x_.resize(steps);
  multipliers_.resize(steps);
  SrbMatrix<double> p_mat = SrbMatrix<double>::Zero();  // P_{i+1}, V_N = 0
  SrbState<double> p_vec = SrbState<double>::Zero();
  for (std::size_t i = steps; i-- > 0;) {
    const SrbMatrix<double>& a = hz.a[i];
    Stage& st = stages_[i];
    const Eigen::Index nu = hz.b[i].cols();
    st.s_mat = p_mat;
    st.s_mat.diagonal() += hz.q_diag;
    st.s_vec = hz.q_diag.cwiseProduct(hz.target[i]) + p_vec;
    SrbMatrix<double> m_mat = st.s_mat;  // M = S - F^T G^-1 F, m = s - F^T G^-1 h
    SrbState<double> m_vec = st.s_vec;
    st.c.setZero();
    st.nv = 0;
    if (nu > 0) {
      st.r_diag.resize(nu);
      for (Eigen::Index k = 0; k < nu; ++k) {
        st.r_diag(k) = (k % kSrbInputsPerFoot == 3) ? hz.moment_weight : hz.force_weight;
      }
      const StageActive none;
      if (!parametrise(active.empty() ? none : active[i], nu, st.u_p, st.z)) {
        return false;
      }
      st.nv = st.z.cols();
      st.c.noalias() = hz.b[i] * st.u_p;
      if (st.nv > 0) {
        st.bz.noalias() = hz.b[i] * st.z;
        const Rows8x13 f = st.bz.transpose() * st.s_mat;  // F~ = (B Z)^T S
        Square8 g = f * st.bz;
        g.noalias() += st.z.transpose() * st.r_diag.asDiagonal() * st.z;
        st.g.compute(g);
        st.h.noalias() = st.bz.transpose() * st.s_vec;
        st.h.noalias() -= st.z.transpose() * st.r_diag.cwiseProduct(st.u_p);
        st.f = f;
        const Rows8x13 ginv_f = st.g.solve(f);
        m_mat.noalias() -= f.transpose() * ginv_f;
        m_vec.noalias() -= ginv_f.transpose() * st.h;
      }
    }
    p_mat.noalias() = a.transpose() * m_mat * a;
    p_vec.noalias() = a.transpose() * (m_vec - m_mat * st.c);
    p_mat = 0.5 * (p_mat + p_mat.transpose()).eval();  // symmetric against rounding
  }
  SrbState<double> x = x0;
  for (std::size_t i = 0; i < steps; ++i) {
    const Stage& st = stages_[i];
    const SrbState<double> y = hz.a[i] * x + st.c;
    if (hz.b[i].cols() == 0) {
      u_[i].resize(0);
      x = y;
    } else if (st.nv > 0) {
      const SrbInputs v = st.g.solve(st.h - st.f * y);
      u_[i] = st.u_p + st.z * v;
      x = y + st.bz * v;
    } else {
      u_[i] = st.u_p;
      x = y;
    }
    x_[i] = x;
  }
  // Multipliers of the active constraints: the stage's input gradient (the cost-to-go's by
  // the costate 2 (S x_{i+1} - s)) is N lambda.
  for (std::size_t i = 0; i < steps; ++i) {
    const Stage& st = stages_[i];
    const Eigen::Index na = active.empty() ? 0 : active[i].normals.cols();
    multipliers_[i].resize(na);
    if (na == 0) {
      continue;
    }
    const SrbInputs grad = 2.0 * st.r_diag.cwiseProduct(u_[i]) +
                           2.0 * hz.b[i].transpose() * (st.s_mat * x_[i] - st.s_vec);
    multipliers_[i] = active[i].normals.colPivHouseholderQr().solve(grad);
  }
  return true;
}

}  // namespace plantar::gait
