#include "knot_derivatives.hpp"

#include <Eigen/Cholesky>

namespace amflat::detail {

KnotDerivativeSolution solve_knot_derivatives(const FlatSegments& seg, const Eigen::VectorXd& x_fixed,
                                              const std::vector<bool>& free, const Eigen::VectorXd& durations,
                                              const Eigen::Vector3d& weights, const std::vector<int>& values,
                                              bool with_hessian) {
  const int n = seg.variables(), nz = 2 * seg.knot_block(), N = seg.segments();
  const int nv = static_cast<int>(values.size()), np = N + nv;
  std::vector<int> v_index(n, -1);  // index of each value parameter among the values
  for (int j = 0; j < nv; ++j) v_index[values[j]] = j;
  // Index of each free variable in F.
  std::vector<int> f_index(n, -1);
  int nf = 0;
  for (int i = 0; i < n; ++i)
    if (free[i]) f_index[i] = nf++;
  KnotDerivativeSolution out;
  out.x = x_fixed;
  for (int s = 0; s < N; ++s) out.x[seg.duration_index(s)] = durations[s];
  for (int i = 0; i < n; ++i)
    if (free[i]) out.x[i] = 0.0;

  std::vector<Eigen::MatrixXd> H(N), dH(N), d2H(with_hessian ? N : 0);
  Eigen::MatrixXd H_FF = Eigen::MatrixXd::Zero(nf, nf);
  Eigen::VectorXd b_F = Eigen::VectorXd::Zero(nf);
  for (int s = 0; s < N; ++s) {
    seg.segment_hessian(s, durations[s], weights, H[s], &dH[s], with_hessian ? &d2H[s] : nullptr);
    const Eigen::VectorXd z0 = seg.segment_knot_values(out.x.data(), s);  // free entries zero
    const Eigen::VectorXd Hz0 = H[s] * z0;
    for (int a = 0; a < nz; ++a) {
      const int fa = f_index[s * seg.knot_block() + a];
      if (fa < 0) continue;
      b_F[fa] += Hz0[a];
      for (int b = 0; b < nz; ++b) {
        const int fb = f_index[s * seg.knot_block() + b];
        if (fb >= 0) H_FF(fa, fb) += H[s](a, b);
      }
    }
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(H_FF);
  if (nf > 0 && llt.info() != Eigen::Success) return out;
  const Eigen::VectorXd F = nf > 0 ? Eigen::VectorXd(llt.solve(-b_F)) : Eigen::VectorXd();
  for (int i = 0; i < n; ++i)
    if (free[i]) out.x[i] = F[f_index[i]];

  out.dx_dp = Eigen::MatrixXd::Zero(n, np);
  out.dcost_dp = Eigen::VectorXd::Zero(np);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(nf, np);  // d(grad_F J)/dp at F*
  for (int s = 0; s < N; ++s) {
    const Eigen::VectorXd z = seg.segment_knot_values(out.x.data(), s);
    const Eigen::VectorXd Hz = H[s] * z;
    out.cost += 0.5 * z.dot(Hz);
    out.dcost_dp[s] = 0.5 * z.dot(dH[s] * z);
    const Eigen::VectorXd dHz = dH[s] * z;
    for (int a = 0; a < nz; ++a) {
      const int fa = f_index[s * seg.knot_block() + a];
      if (fa >= 0) R(fa, s) += dHz[a];
      const int va = v_index[s * seg.knot_block() + a];
      if (va < 0) continue;
      out.dcost_dp[N + va] += Hz[a];
      for (int b = 0; b < nz; ++b) {
        const int fb = f_index[s * seg.knot_block() + b];
        if (fb >= 0) R(fb, N + va) += H[s](b, a);
      }
    }
    out.dx_dp(seg.duration_index(s), s) = 1.0;
  }
  for (int j = 0; j < nv; ++j) out.dx_dp(values[j], N + j) = 1.0;
  if (nf > 0) {
    const Eigen::MatrixXd dF = llt.solve(-R);
    for (int i = 0; i < n; ++i)
      if (free[i]) out.dx_dp.row(i) = dF.row(f_index[i]);
  }
  if (with_hessian) {
    // J = sum_s 1/2 z_s^T H_s(T_s) z_s with z_s linear in x: the x block is Z^T H Z, the
    // (x, T_s) block dH_s z_s, the (T_s, T_s) entry 1/2 z_s^T d2H_s z_s.
    out.d2cost_dp2 = Eigen::MatrixXd::Zero(np, np);
    for (int s = 0; s < N; ++s) {
      const Eigen::MatrixXd Z = out.dx_dp.middleRows(s * seg.knot_block(), nz);
      const Eigen::VectorXd z = seg.segment_knot_values(out.x.data(), s);
      out.d2cost_dp2.noalias() += Z.transpose() * H[s] * Z;
      const Eigen::VectorXd mixed = Z.transpose() * (dH[s] * z);
      out.d2cost_dp2.col(s) += mixed;
      out.d2cost_dp2.row(s) += mixed.transpose();
      out.d2cost_dp2(s, s) += 0.5 * z.dot(d2H[s] * z);
    }
  }
  out.ok = true;
  return out;
}

}  // namespace amflat::detail
