#include "knot_derivatives.hpp"

#include <Eigen/Cholesky>

namespace amflat::detail {

KnotDerivativeSolution solve_knot_derivatives(const FlatSegments& seg, const Eigen::VectorXd& x_fixed,
                                              const std::vector<bool>& free, const Eigen::VectorXd& durations,
                                              const Eigen::Vector3d& weights) {
  const int n = seg.variables(), nz = 2 * seg.knot_block(), N = seg.segments();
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

  std::vector<Eigen::MatrixXd> H(N), dH(N);
  Eigen::MatrixXd H_FF = Eigen::MatrixXd::Zero(nf, nf);
  Eigen::VectorXd b_F = Eigen::VectorXd::Zero(nf);
  for (int s = 0; s < N; ++s) {
    seg.segment_hessian(s, durations[s], weights, H[s], &dH[s]);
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

  out.dx_dT = Eigen::MatrixXd::Zero(n, N);
  out.dcost_dT = Eigen::VectorXd::Zero(N);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(nf, N);  // d(grad_F J)/dT_s at F*
  for (int s = 0; s < N; ++s) {
    const Eigen::VectorXd z = seg.segment_knot_values(out.x.data(), s);
    out.cost += 0.5 * z.dot(H[s] * z);
    out.dcost_dT[s] = 0.5 * z.dot(dH[s] * z);
    const Eigen::VectorXd dHz = dH[s] * z;
    for (int a = 0; a < nz; ++a) {
      const int fa = f_index[s * seg.knot_block() + a];
      if (fa >= 0) R(fa, s) += dHz[a];
    }
    out.dx_dT(seg.duration_index(s), s) = 1.0;
  }
  if (nf > 0) {
    const Eigen::MatrixXd dF = llt.solve(-R);
    for (int i = 0; i < n; ++i)
      if (free[i]) out.dx_dT.row(i) = dF.row(f_index[i]);
  }
  out.ok = true;
  return out;
}

}  // namespace amflat::detail
