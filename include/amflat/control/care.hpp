// The continuous-time algebraic Riccati equation A^T P + P A - P B R^{-1} B^T P + Q = 0.
#pragma once

#include <Eigen/Core>

namespace amflat {

struct CareSolution {
  Eigen::MatrixXd P;        // the stabilizing solution, symmetric positive semidefinite
  double residual = 0.0;    // ||A^T P + P A - P G P + Q|| relative to the norms of its terms
  int iterations = 0;       // sign-function iterations
  bool converged = false;   // residual < 1e-6 and A - B R^{-1} B^T P Hurwitz
};

// The stabilizing solution from the stable invariant subspace of the Hamiltonian
// H = [A, -B R^{-1} B^T; -Q, -A^T], found with the matrix sign function (Newton iteration
// with determinant scaling), which needs no eigenvalue ordering. Requires (A, B)
// stabilizable and (Q^1/2, A) detectable; R symmetric positive definite.
CareSolution solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R);

}  // namespace amflat
