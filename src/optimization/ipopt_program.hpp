// A program as an Ipopt TNLP (internal): Ipopt's view of a Program (the trajectory program),
// with the dense BFGS Hessian (Ipopt's "exact" option) or Ipopt's limited-memory one, warm
// starts and the stall watch.
#pragma once

#include "dense_bfgs.hpp"
#include "stall_watch.hpp"
#include "program.hpp"

#include <coin/IpTNLP.hpp>

#include <Eigen/Core>

namespace amflat::detail {

class IpoptProgram final : public Ipopt::TNLP {
 public:
  // warm_start: the multipliers to start from, one per variable bound and per row. Null:
  // Ipopt's own initialization. dense_bfgs: eval_h's own Hessian, else none (Ipopt's
  // limited-memory one).
  IpoptProgram(Program& program, bool dense_bfgs, const ProgramMultipliers* warm_start = nullptr);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n, Ipopt::Number* x_scaling,
                              bool& use_g_scaling, Ipopt::Index m, Ipopt::Number* g_scaling) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  // Stops a stalled solve (see stalled()).
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number d_norm,
                             Ipopt::Number regularization_size, Ipopt::Number alpha_du, Ipopt::Number alpha_pr,
                             Ipopt::Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  const Eigen::VectorXd& solution() const { return solution_; }
  const ProgramMultipliers& multipliers() const { return multipliers_; }
  double objective() const { return objective_; }
  int iterations() const { return iterations_; }
  bool has_solution() const { return solution_.size() > 0; }
  // The solve was stopped because the best feasible iterate's objective had not improved
  // (StallWatch); solution() is that iterate. Clearance rows against flat faces are not
  // differentiable where a part's face or edge is parallel to the obstacle's (the closest
  // point jumps from corner to corner), and there Ipopt's dual infeasibility stays of order
  // 0.1 while the iterate only circles; the fine check certifies what comes out, not Ipopt's
  // optimality test.
  bool stalled() const { return stall_watch_.stalled(); }

 private:
  bool rows_at(const double* x);

  Program& program_;
  bool dense_bfgs_;
  const ProgramMultipliers* warm_start_;
  ProgramMultipliers multipliers_;
  Eigen::VectorXd solution_;
  // The BFGS state: the last point, its gradient of f and Jacobian of g.
  DenseBfgs bfgs_;
  Eigen::VectorXd bfgs_p_, bfgs_grad_f_;
  Eigen::MatrixXd bfgs_J_;
  double objective_ = 0.0;
  int iterations_ = 0;
  Eigen::VectorXd iterate_p_;  // the current iterate, as eval_h last saw it (for the watch)
  StallWatch stall_watch_;
};

}  // namespace amflat::detail
