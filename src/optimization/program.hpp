// A smooth nonlinear program as the solvers see it (internal): minimize f(p) subject to
// lower <= g(p) <= upper and p_lower <= p <= p_upper, with dense first derivatives. The
// trajectory program (trajectory_program.hpp) is one; the solvers (ipopt_program.hpp,
// sqp_solver.hpp) take any, so that each can be tested on problems with known solutions.
#pragma once

#include <Eigen/Core>

namespace amflat::detail {

// A solution's multipliers, with grad f + J^T lambda - z_L + z_U = 0 there (Ipopt's
// convention): of the variables' bounds (z_L, z_U >= 0) and of the rows (lambda, in row
// order; > 0 where an upper bound holds, < 0 where a lower one does).
struct ProgramMultipliers {
  Eigen::VectorXd z_L, z_U, lambda;
};

class Program {
 public:
  virtual ~Program() = default;
  virtual int variables() const = 0;
  virtual int rows() const = 0;
  virtual Eigen::VectorXd start() const = 0;
  // Infinite where there is no bound; lower == upper is an equality row.
  virtual void variable_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const = 0;
  virtual void row_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const = 0;
  // Factors that bring the objective and each row to order one (the solvers work in them).
  virtual double objective_scaling() const { return 1.0; }
  virtual Eigen::VectorXd row_scaling() const { return Eigen::VectorXd::Ones(rows()); }

  // Moves to p (variables() entries). False where the program is not defined there.
  virtual bool set_point(const double* p) = 0;
  // At the point set (after a true set_point):
  virtual double objective() const = 0;
  virtual Eigen::VectorXd objective_gradient() const = 0;
  // The objective's Hessian at p (unscaled; it need not be definite), where the program can
  // give one cheaply; false otherwise. Leaves the point set by set_point as it was.
  virtual bool objective_hessian(const Eigen::VectorXd& /*p*/, Eigen::MatrixXd& /*H*/) const { return false; }
  // The rows and their Jacobian (rows() x variables()); false where they are not defined.
  virtual bool evaluate_rows() = 0;
  // The rows' values alone, where that is cheaper (row_jacobian() then is not updated).
  virtual bool evaluate_row_values() { return evaluate_rows(); }
  virtual const Eigen::VectorXd& row_values() const = 0;
  virtual const Eigen::MatrixXd& row_jacobian() const = 0;
};

}  // namespace amflat::detail
