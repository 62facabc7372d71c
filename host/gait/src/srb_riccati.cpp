#include "plantar/gait/srb_riccati.hpp"

namespace plantar::gait {

void SrbRiccati::solve(const SrbState<double>& x0, const SrbHorizon& hz) {
  const std::size_t steps = hz.a.size();
  stages_.resize(steps);
  u_.resize(steps);
  x_.resize(steps);
  SrbMatrix<double> p_mat = SrbMatrix<double>::Zero();  // P_{i+1}, V_N = 0
  SrbState<double> p_vec = SrbState<double>::Zero();
  for (std::size_t i = steps; i-- > 0;) {
    const SrbMatrix<double>& a = hz.a[i];
    const SrbInputMatrix& b = hz.b[i];
    SrbMatrix<double> s_mat = p_mat;
    s_mat.diagonal() += hz.q_diag;
    const SrbState<double> s_vec = hz.q_diag.cwiseProduct(hz.target[i]) + p_vec;
    const SrbMatrix<double> sa = s_mat * a;
    p_mat.noalias() = a.transpose() * sa;
    p_vec.noalias() = a.transpose() * s_vec;
    Stage& st = stages_[i];
    const auto nu = b.cols();
    if (nu > 0) {
      const Eigen::Matrix<double, Eigen::Dynamic, kSrbStates, 0, 8, kSrbStates> bts =
          b.transpose() * s_mat;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8> g = bts * b;
      for (Eigen::Index k = 0; k < nu; ++k) {
        g(k, k) += (k % kSrbInputsPerFoot == 3) ? hz.moment_weight : hz.force_weight;
      }
      st.g.compute(g);
      st.f.noalias() = b.transpose() * sa;
      st.h.noalias() = b.transpose() * s_vec;
      const Eigen::Matrix<double, Eigen::Dynamic, kSrbStates, 0, 8, kSrbStates> ginv_f =
          st.g.solve(st.f);
      p_mat.noalias() -= st.f.transpose() * ginv_f;
      p_vec.noalias() -= ginv_f.transpose() * st.h;
    } else {
      st.f.resize(0, kSrbStates);
      st.h.resize(0);
    }
    p_mat = 0.5 * (p_mat + p_mat.transpose()).eval();  // keep it symmetric against rounding
  }
  SrbState<double> x = x0;
  for (std::size_t i = 0; i < steps; ++i) {
    const Stage& st = stages_[i];
    if (st.h.size() > 0) {
      u_[i] = st.g.solve(st.h - st.f * x);
      x = hz.a[i] * x + hz.b[i] * u_[i];
    } else {
      u_[i].resize(0);
      x = hz.a[i] * x;
    }
    x_[i] = x;
  }
}

}  // namespace plantar::gait
