// A dense damped-BFGS approximation of a Lagrangian's Hessian (internal), for problems of few
// variables (the durations and the knot values): one small dense matrix, where a
// limited-memory update costs a solver extra backsolves per iteration.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>

namespace amflat::detail {

class DenseBfgs {
 public:
  bool started() const { return B_.rows() > 0; }
  // B = scale I (n x n).
  void start(int n, double scale) { B_ = Eigen::MatrixXd::Identity(n, n) * std::max(scale, 1e-8); }
  // The step s and the change y of the Lagrangian's gradient over it (with the same
  // multipliers at both ends). Powell's damping keeps B positive definite where the
  // curvature along s is negative.
  void update(const Eigen::VectorXd& s, const Eigen::VectorXd& y) {
    const Eigen::VectorXd Bs = B_ * s;
    const double sBs = s.dot(Bs), sy = s.dot(y);
    const double theta = sy >= 0.2 * sBs ? 1.0 : 0.8 * sBs / (sBs - sy);
    const Eigen::VectorXd r = theta * y + (1.0 - theta) * Bs;
    const double sr = s.dot(r);
    if (sBs > 0.0 && sr > 0.0) B_ += r * r.transpose() / sr - Bs * Bs.transpose() / sBs;
  }
  void start(const Eigen::MatrixXd& B) { B_ = B; }
  // B = H with its eigenvalues raised to at least `floor` times its largest (and 1e-8): the
  // nearest well-conditioned positive definite matrix with H's eigenvectors.
  void start_definite(const Eigen::MatrixXd& H, double floor = 1e-6) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (H + H.transpose()));
    const Eigen::VectorXd& values = eigen.eigenvalues();
    const double lowest = std::max(1e-8, floor * values.cwiseAbs().maxCoeff());
    B_ = eigen.eigenvectors() * values.cwiseMax(lowest).asDiagonal() * eigen.eigenvectors().transpose();
  }
  const Eigen::MatrixXd& matrix() const { return B_; }

 private:
  Eigen::MatrixXd B_;
};

}  // namespace amflat::detail
