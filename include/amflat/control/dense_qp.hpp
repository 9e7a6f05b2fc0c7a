// A small dense strictly convex QP solver (the CLF-QP runs one per control step):
//   minimize 1/2 x^T H x + g^T x  subject to  C x <= d,
// by the dual active-set method of Goldfarb and Idnani (1983): it starts from the
// unconstrained minimum and adds violated constraints one at a time, keeping the iterate
// dual feasible, so it terminates finitely and detects infeasibility. H must be symmetric
// positive definite. Tested against ALGLIB's minqp on random problems.
#pragma once

#include "amflat/math/small_cholesky.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat {

struct QpResult {
  enum class Status { Optimal, Infeasible, NotPositiveDefinite, IterationLimit };
  Status status = Status::Optimal;
  Eigen::VectorXd x;           // the minimizer (when Optimal)
  Eigen::VectorXd multipliers; // Lagrange multipliers of C x <= d, >= 0
  double objective = 0.0;      // 1/2 x^T H x + g^T x
  int iterations = 0;
};

QpResult solve_dense_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                        const Eigen::VectorXd& d);

// The solver's scratch, for a caller that solves problems of one size again and again (the
// CLF-QP, at every control update): sized by the first solve, reused by the next ones, so
// that they allocate nothing. Its contents between solves mean nothing.
struct DenseQpWorkspace {
  Eigen::MatrixXd C_unit, J, R;
  Eigen::VectorXd d_unit, norm, normal, dv, z, r;
  SmallCholesky<Eigen::MatrixXd> llt;
  std::vector<int> active_index;
  std::vector<double> u;
};

// The same into `out` (its x and multipliers reused; x is set only when Optimal).
void solve_dense_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                    const Eigen::VectorXd& d, DenseQpWorkspace& work, QpResult& out);

const char* to_string(QpResult::Status status);

}  // namespace amflat
