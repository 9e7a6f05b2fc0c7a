#include "ipopt_program.hpp"

#include <coin/IpIpoptData.hpp>

#include <algorithm>
#include <cmath>

namespace amflat::detail {

namespace {
constexpr double kNoBound = 1e19;  // Ipopt's infinity

void copy_bounds(const Eigen::VectorXd& v, Ipopt::Number* out) {
  for (Eigen::Index i = 0; i < v.size(); ++i) out[i] = std::clamp(v[i], -kNoBound, kNoBound);
}
}  // namespace

IpoptProgram::IpoptProgram(Program& program, bool dense_bfgs, const ProgramMultipliers* warm_start)
    : program_(program), dense_bfgs_(dense_bfgs), warm_start_(warm_start) {}

bool IpoptProgram::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                                IndexStyleEnum& index_style) {
  n = program_.variables();
  m = program_.rows();
  nnz_jac_g = m * n;  // every knot derivative depends on every duration and value
  nnz_h_lag = dense_bfgs_ ? n * (n + 1) / 2 : 0;
  index_style = C_STYLE;
  return true;
}

bool IpoptProgram::get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                                   Ipopt::Number* g_l, Ipopt::Number* g_u) {
  Eigen::VectorXd lower, upper;
  program_.variable_bounds(lower, upper);
  copy_bounds(lower, x_l);
  copy_bounds(upper, x_u);
  program_.row_bounds(lower, upper);
  copy_bounds(lower, g_l);
  copy_bounds(upper, g_u);
  return true;
}

bool IpoptProgram::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                                      Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) {
  if ((init_z || init_lambda) && !warm_start_) return false;
  if (init_x) {
    const Eigen::VectorXd p = program_.start();
    std::copy_n(p.data(), n, x);
  }
  if (init_z && warm_start_->z_L.size() != n) return false;
  if (init_z) {
    std::copy_n(warm_start_->z_L.data(), n, z_L);
    std::copy_n(warm_start_->z_U.data(), n, z_U);
  }
  if (init_lambda) {
    if (warm_start_->lambda.size() != m) return false;
    std::copy_n(warm_start_->lambda.data(), m, lambda);
  }
  return true;
}

bool IpoptProgram::get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index, Ipopt::Number*,
                                          bool& use_g_scaling, Ipopt::Index m, Ipopt::Number* g_scaling) {
  obj_scaling = program_.objective_scaling();
  use_x_scaling = false;
  use_g_scaling = true;
  const Eigen::VectorXd scaling = program_.row_scaling();
  std::copy_n(scaling.data(), m, g_scaling);
  return true;
}

bool IpoptProgram::eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) {
  if (!program_.set_point(x)) return false;
  obj_value = program_.objective();
  return std::isfinite(obj_value);
}

bool IpoptProgram::eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) {
  if (!program_.set_point(x)) return false;
  const Eigen::VectorXd grad = program_.objective_gradient();
  std::copy_n(grad.data(), n, grad_f);
  return true;
}

bool IpoptProgram::rows_at(const double* x) { return program_.set_point(x) && program_.evaluate_rows(); }

bool IpoptProgram::eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) {
  if (!rows_at(x)) return false;  // a singular point: Ipopt backs off the step
  std::copy_n(program_.row_values().data(), m, g);
  return true;
}

bool IpoptProgram::eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  if (!values) {
    for (int i = 0, e = 0; i < m; ++i)
      for (int s = 0; s < n; ++s, ++e) iRow[e] = i, jCol[e] = s;
    return true;
  }
  if (!rows_at(x)) return false;
  const Eigen::MatrixXd& J = program_.row_jacobian();
  for (int i = 0, e = 0; i < m; ++i)
    for (int s = 0; s < n; ++s, ++e) values[e] = J(i, s);
  return true;
}

bool IpoptProgram::eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index m,
                          const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
                          Ipopt::Number* values) {
  if (!values) {
    for (int i = 0, e = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j, ++e) iRow[e] = i, jCol[e] = j;
    return true;
  }
  if (!rows_at(x)) return false;
  const Eigen::VectorXd grad_f = program_.objective_gradient();
  const Eigen::MatrixXd& J = program_.row_jacobian();
  const Eigen::Map<const Eigen::VectorXd> p(x, n), l(lambda, m);
  iterate_p_ = p;  // Ipopt's current iterate (for the stall watch)
  if (!bfgs_.started()) {
    bfgs_.start(n, std::abs(obj_factor) * grad_f.norm() / std::max(1.0, p.norm()));
  } else {
    const Eigen::VectorXd s = p - bfgs_p_;
    // y with the current multipliers at both points: the Lagrangian's gradient change.
    if (s.norm() > 1e-14 * std::max(1.0, p.norm()))
      bfgs_.update(s, obj_factor * (grad_f - bfgs_grad_f_) + (J - bfgs_J_).transpose() * l);
  }
  bfgs_p_ = p;
  bfgs_grad_f_ = grad_f;
  bfgs_J_ = J;
  const Eigen::MatrixXd& B = bfgs_.matrix();
  for (int i = 0, e = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j, ++e) values[e] = B(i, j);
  return true;
}

bool IpoptProgram::intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index, Ipopt::Number obj_value,
                                         Ipopt::Number inf_pr, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                                         Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  // Ipopt calls eval_h at the current iterate before this callback; without it (the
  // limited-memory Hessian) there is no iterate to keep and no watch.
  const bool going = stall_watch_.offer(mode == Ipopt::RegularMode ? iterate_p_ : Eigen::VectorXd(), obj_value, inf_pr);
  iterate_p_.resize(0);
  return going;  // false: User_Requested_Stop
}

void IpoptProgram::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                                     const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                                     const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                     const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) {
  solution_ = stalled() ? stall_watch_.best() : Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(x, n));
  if (stalled()) obj_value = stall_watch_.best_objective();
  multipliers_ = {Eigen::Map<const Eigen::VectorXd>(z_L, n), Eigen::Map<const Eigen::VectorXd>(z_U, n),
                  Eigen::Map<const Eigen::VectorXd>(lambda, m)};
  objective_ = obj_value;
  iterations_ = ip_data ? ip_data->iter_count() : 0;
}

}  // namespace amflat::detail
