#include "amflat/control/care.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

#include <cmath>

namespace amflat {
namespace {

constexpr int kMaxIterations = 100;
constexpr double kTolerance = 1e-10;  // relative change of the sign iterate (Newton steps polish)

// Relative to the size of the terms, so that a large P is judged fairly.
double care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd AtP = A.transpose() * P, PGP = P * G * P;
  const double scale = 2.0 * AtP.norm() + PGP.norm() + Q.norm();
  return (AtP + AtP.transpose() - PGP + Q).norm() / std::max(scale, 1e-300);
}

bool hurwitz(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().real().maxCoeff() < 0.0;
}

// X solving Ac^T X + X Ac + C = 0, through its Kronecker form (n <= ~40 here).
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& C) {
  const Eigen::Index n = Ac.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // vec(Ac^T X + X Ac) = (I (x) Ac^T + Ac^T (x) I) vec(X).
  Eigen::MatrixXd K(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      K.block(i * n, j * n, n, n) = Ac(j, i) * I;
      if (i == j) K.block(i * n, j * n, n, n) += Ac.transpose();
    }
  }
  const Eigen::VectorXd x = K.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(C.data(), n * n));
  Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

}  // namespace

CareSolution solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
  Eigen::MatrixXd Z(2 * n, 2 * n);
  Z << A, -G, -Q, -A.transpose();

  CareSolution out;
  for (out.iterations = 1; out.iterations <= kMaxIterations; ++out.iterations) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    // Determinant scaling |det Z|^(-1/2n) speeds convergence; taken in logs against overflow.
    double log_abs_det = 0.0;
    for (Eigen::Index i = 0; i < 2 * n; ++i) log_abs_det += std::log(std::abs(lu.matrixLU()(i, i)));
    const double c = std::exp(-log_abs_det / (2.0 * n));
    if (!std::isfinite(c)) return out;  // H has eigenvalues on the imaginary axis
    const Eigen::MatrixXd next = 0.5 * (c * Z + lu.inverse() / c);
    const double change = (next - Z).norm();
    Z = next;
    if (change <= kTolerance * Z.norm()) break;
  }
  // sign(H) = W: the stable subspace is the null space of W + I, so
  // [W12; W22 + I] P = -[W11 + I; W21].
  Eigen::MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + Eigen::MatrixXd::Identity(n, n);
  rhs << Z.topLeftCorner(n, n) + Eigen::MatrixXd::Identity(n, n), Z.bottomLeftCorner(n, n);
  Eigen::MatrixXd P = -lhs.colPivHouseholderQr().solve(rhs);
  P = 0.5 * (P + P.transpose());
  // Newton-Kleinman steps polish the sign-function solution to rounding level:
  // (A - G P)^T P+ + P+ (A - G P) + Q + P G P = 0.
  double residual = care_residual(A, G, Q, P);
  for (int step = 0; step < 6 && P.allFinite() && residual > 1e-14; ++step) {
    const Eigen::MatrixXd refined = solve_lyapunov(A - G * P, Q + P * G * P);
    const double refined_residual = care_residual(A, G, Q, refined);
    if (!(refined_residual < residual)) break;
    P = refined;
    residual = refined_residual;
  }
  out.P = P;
  out.residual = residual;
  // Stabilizing means A - G P is Hurwitz; an uncontrollable unstable mode fails here.
  out.converged = P.allFinite() && out.residual < 1e-6 && hurwitz(A - G * P);
  return out;
}

}  // namespace amflat
