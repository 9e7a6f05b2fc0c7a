#include "time_allocation_nlp.hpp"

#include <coin/IpIpoptData.hpp>

#include <algorithm>
#include <cmath>

namespace amflat::detail {

namespace {
constexpr double kNoBound = 1e19;  // Ipopt's infinity
}  // namespace

TimeAllocationNlp::TimeAllocationNlp(const TimeAllocationData& data, const NlpMultipliers* warm_start)
    : data_(data), warm_start_(warm_start) {}

bool TimeAllocationNlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                                     IndexStyleEnum& index_style) {
  n = data_.segments.segments();
  m = static_cast<int>(data_.points.size()) * rows_per_point();
  nnz_jac_g = m * n;  // every knot derivative depends on every duration
  nnz_h_lag = 0;
  index_style = C_STYLE;
  return true;
}

bool TimeAllocationNlp::get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                                        Ipopt::Number* g_l, Ipopt::Number* g_u) {
  std::copy_n(data_.T_lower.data(), n, x_l);
  std::copy_n(data_.T_upper.data(), n, x_u);
  // Each bound pulled in by 1e-4 of its half range (of its scale, one-sided): Ipopt meets
  // bounds to its tolerances, and the fine check then finds the trajectory inside the bounds
  // themselves.
  const int r = rows_per_point();
  const LimitSet& limits = *data_.limits;
  Eigen::VectorXd lower(r), upper(r);
  for (int i = 0; i < r; ++i) {
    const double lo = limits.row_lower()[i], hi = limits.row_upper()[i];
    const double inset = 1e-4 * (std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (hi - lo) : limits.row_scale()[i]);
    lower[i] = std::isfinite(lo) ? lo + inset : -kNoBound;
    upper[i] = std::isfinite(hi) ? hi - inset : kNoBound;
  }
  for (std::size_t p = 0; p < data_.points.size(); ++p) {
    std::copy_n(lower.data(), r, g_l + p * r);
    std::copy_n(upper.data(), r, g_u + p * r);
  }
  return true;
}

bool TimeAllocationNlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                                           Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                                           Ipopt::Number* lambda) {
  if ((init_z || init_lambda) && !warm_start_) return false;
  if (init_x) std::copy_n(data_.T_start.data(), n, x);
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

bool TimeAllocationNlp::get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index,
                                               Ipopt::Number*, bool& use_g_scaling, Ipopt::Index m,
                                               Ipopt::Number* g_scaling) {
  // The objective by its size at the start; each row by its bound's size.
  const KnotDerivativeSolution start = solve_knot_derivatives(data_.segments, data_.x_fixed, data_.free, data_.T_start,
                                                              data_.smoothness_weights);
  const double f0 = start.cost + data_.time_weight * data_.T_start.sum();
  obj_scaling = std::isfinite(f0) && f0 > 0.0 ? 10.0 / f0 : 1.0;
  use_x_scaling = false;
  use_g_scaling = true;
  const int r = rows_per_point();
  for (int i = 0; i < m; ++i) {
    g_scaling[i] = 1.0 / std::clamp(data_.limits->row_scale()[i % r], 1e-3, 1e3);
  }
  return true;
}

bool TimeAllocationNlp::update(const double* T) {
  const int N = data_.segments.segments();
  if (cached_T_.size() == N && std::equal(T, T + N, cached_T_.data())) return cached_ok_;
  cached_T_ = Eigen::Map<const Eigen::VectorXd>(T, N);
  constraints_ready_ = false;
  knots_ = solve_knot_derivatives(data_.segments, data_.x_fixed, data_.free, cached_T_, data_.smoothness_weights);
  cached_ok_ = knots_.ok && knots_.x.allFinite();
  return cached_ok_;
}

bool TimeAllocationNlp::eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) {
  if (!update(x)) return false;
  obj_value = knots_.cost + data_.time_weight * cached_T_.sum();
  return std::isfinite(obj_value);
}

bool TimeAllocationNlp::eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) {
  if (!update(x)) return false;
  for (int s = 0; s < n; ++s) grad_f[s] = knots_.dcost_dT[s] + data_.time_weight;
  return true;
}

bool TimeAllocationNlp::eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) {
  if (!update(x)) return false;
  if (!constraints_ready_) {
    const FlatSegments& seg = data_.segments;
    const int r = rows_per_point(), N = seg.segments(), nl = seg.local_variables();
    g_.resize(static_cast<int>(data_.points.size()) * r);
    dg_dT_.resize(g_.size(), N);
    Eigen::MatrixXd d_sigma, d_values, dlocal_dT(nl, N);
    Eigen::VectorXd values;
    for (std::size_t p = 0; p < data_.points.size(); ++p) {
      const CollocationPoint& point = data_.points[p];
      const FlatOutputs sigma = seg.evaluate(knots_.x.data(), point.segment, point.u, &d_sigma);
      const FlatnessJacobian map = flatness_map_with_jacobian(data_.segment_models[point.segment], sigma);
      if (!data_.limits->row_values(map, values, &d_values))
        return cached_ok_ = false;  // a singular point: Ipopt backs off the step
      for (int l = 0; l < nl; ++l) dlocal_dT.row(l) = knots_.dx_dT.row(seg.global_index(point.segment, l));
      g_.segment(p * r, r) = values;
      dg_dT_.middleRows(p * r, r).noalias() = d_values * (d_sigma * dlocal_dT);
    }
    constraints_ready_ = true;
  }
  std::copy_n(g_.data(), m, g);
  return true;
}

bool TimeAllocationNlp::eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index,
                                   Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  if (!values) {
    for (int i = 0, e = 0; i < m; ++i)
      for (int s = 0; s < n; ++s, ++e) iRow[e] = i, jCol[e] = s;
    return true;
  }
  std::vector<double> g(m);
  if (!eval_g(n, x, new_x, m, g.data())) return false;
  for (int i = 0, e = 0; i < m; ++i)
    for (int s = 0; s < n; ++s, ++e) values[e] = dg_dT_(i, s);
  return true;
}

void TimeAllocationNlp::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                                          const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                                          const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                          const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) {
  solution_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  multipliers_ = {Eigen::Map<const Eigen::VectorXd>(z_L, n), Eigen::Map<const Eigen::VectorXd>(z_U, n),
                  Eigen::Map<const Eigen::VectorXd>(lambda, m)};
  objective_ = obj_value;
  iterations_ = ip_data ? ip_data->iter_count() : 0;
}

}  // namespace amflat::detail
