#include "time_allocation_nlp.hpp"

#include <coin/IpIpoptData.hpp>

#include <algorithm>
#include <cmath>

namespace amflat::detail {

namespace {
constexpr double kNoBound = 1e19;  // Ipopt's infinity
}  // namespace

Eigen::VectorXd fixed_with_values(const TimeAllocationData& d, const Eigen::VectorXd& p) {
  Eigen::VectorXd x = d.x_fixed;
  const int N = d.segments.segments();
  for (std::size_t j = 0; j < d.values.size(); ++j) x[d.values[j]] = p[N + static_cast<Eigen::Index>(j)];
  return x;
}

TimeAllocationNlp::TimeAllocationNlp(const TimeAllocationData& data, const NlpMultipliers* warm_start)
    : data_(data), warm_start_(warm_start) {}

int TimeAllocationNlp::clearance_rows_count() const {
  if (!data_.checker) return 0;
  int rows = 0;
  for (const auto& point_rows : data_.clearance.rows) rows += static_cast<int>(point_rows.size());
  return rows;
}

double TimeAllocationNlp::travel_cost(Eigen::VectorXd* grad_p) const {
  const FlatSegments& seg = data_.segments;
  const int N = seg.segments();
  if (grad_p) grad_p->setZero(N + static_cast<Eigen::Index>(data_.values.size()));
  if (data_.travel_weights.size() != seg.angles()) return 0.0;
  Eigen::VectorXd grad_x;
  if (grad_p) grad_x = Eigen::VectorXd::Zero(knots_.x.size());
  double cost = 0.0;
  for (int i = 0; i + 1 < seg.knots(); ++i)
    for (int a = 0; a < seg.angles(); ++a) {
      const double w = data_.travel_weights[a];
      if (w == 0.0) continue;
      const int i0 = seg.angle_index(i, 0, a), i1 = seg.angle_index(i + 1, 0, a);
      const double step = knots_.x[i1] - knots_.x[i0];
      cost += w * step * step;
      if (grad_p) grad_x[i1] += 2.0 * w * step, grad_x[i0] -= 2.0 * w * step;
    }
  if (grad_p)
    for (std::size_t j = 0; j < data_.values.size(); ++j) (*grad_p)[N + static_cast<Eigen::Index>(j)] = grad_x[data_.values[j]];
  return cost;
}

bool TimeAllocationNlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                                     IndexStyleEnum& index_style) {
  n = data_.segments.segments() + static_cast<int>(data_.values.size());
  m = clearance_row_offset() + clearance_rows_count();
  nnz_jac_g = m * n;  // every knot derivative depends on every duration and value
  nnz_h_lag = data_.dense_bfgs ? n * (n + 1) / 2 : 0;
  index_style = C_STYLE;
  return true;
}

namespace {

// How far row i's bounds are pulled in: 1e-4 of its half range (of its scale, one-sided).
double bound_inset(const LimitSet& limits, int i) {
  const double lo = limits.row_lower()[i], hi = limits.row_upper()[i];
  return 1e-4 * (std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (hi - lo) : limits.row_scale()[i]);
}

}  // namespace

std::vector<std::vector<TimeAllocationNlp::ExactBound>> TimeAllocationNlp::exact_bounds() const {
  const FlatSegments& seg = data_.segments;
  const LimitSet& limits = *data_.limits;
  const int r = rows_per_point();
  std::vector<std::vector<ExactBound>> exact(static_cast<std::size_t>(seg.segments()));
  // Knots where nothing moves: at rest, their values not variables (the task's points).
  std::vector<bool> pinned(static_cast<std::size_t>(seg.knots()), true);
  for (int j = 0; j < seg.knots(); ++j)
    for (int i = j * seg.knot_block(); i < (j + 1) * seg.knot_block(); ++i)
      if (data_.free[static_cast<std::size_t>(i)]) pinned[static_cast<std::size_t>(j)] = false;
  for (int v : data_.values)
    if (v < seg.knots() * seg.knot_block()) pinned[static_cast<std::size_t>(v / seg.knot_block())] = false;
  Eigen::VectorXd p(seg.segments() + static_cast<Eigen::Index>(data_.values.size()));
  p << data_.T_start, data_.values_start;
  Eigen::VectorXd x = fixed_with_values(data_, p);
  for (int s = 0; s < seg.segments(); ++s) x[seg.duration_index(s)] = data_.T_start[s];
  Eigen::VectorXd values;
  // Each side of a pinned knot with its own segment's model: arriving at a grasp the rows
  // carry the old payload, leaving it the new one.
  for (int j = 0; j < seg.knots(); ++j) {
    if (!pinned[static_cast<std::size_t>(j)]) continue;
    for (const int segment : {j - 1, j}) {
      if (segment < 0 || segment >= seg.segments()) continue;
      const FlatOutputs sigma = seg.evaluate(x.data(), segment, segment == j ? 0.0 : 1.0);
      const FlatnessJacobian map =
          flatness_map_with_jacobian(data_.segment_models[static_cast<std::size_t>(segment)], sigma);
      if (!limits.row_values(map, values, nullptr)) continue;
      std::vector<ExactBound>& keep = exact[static_cast<std::size_t>(segment)];
      for (int i = 0; i < r; ++i) {
        const double lo = limits.row_lower()[i], hi = limits.row_upper()[i], inset = bound_inset(limits, i);
        const bool lower = values[i] < lo + inset, upper = values[i] > hi - inset;
        if (!lower && !upper) continue;
        keep.resize(static_cast<std::size_t>(r));
        keep[static_cast<std::size_t>(i)].lower = keep[static_cast<std::size_t>(i)].lower || lower;
        keep[static_cast<std::size_t>(i)].upper = keep[static_cast<std::size_t>(i)].upper || upper;
      }
    }
  }
  return exact;
}

bool TimeAllocationNlp::get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                                        Ipopt::Number* g_l, Ipopt::Number* g_u) {
  const int N = data_.segments.segments();
  std::copy_n(data_.T_lower.data(), N, x_l);
  std::copy_n(data_.T_upper.data(), N, x_u);
  std::fill(x_l + N, x_l + n, -kNoBound);
  std::fill(x_u + N, x_u + n, kNoBound);
  if (data_.values_lower.size() == n - N) std::copy_n(data_.values_lower.data(), n - N, x_l + N);
  if (data_.values_upper.size() == n - N) std::copy_n(data_.values_upper.data(), n - N, x_u + N);
  // Each bound pulled in (bound_inset): Ipopt meets bounds to its tolerances, and the fine
  // check then finds the trajectory inside the bounds themselves.
  const int r = rows_per_point();
  const LimitSet& limits = *data_.limits;
  Eigen::VectorXd lower(r), upper(r);
  for (int i = 0; i < r; ++i) {
    const double lo = limits.row_lower()[i], hi = limits.row_upper()[i], inset = bound_inset(limits, i);
    lower[i] = std::isfinite(lo) ? lo + inset : -kNoBound;
    upper[i] = std::isfinite(hi) ? hi - inset : kNoBound;
  }
  // A bound a task point itself touches (a joint at its stop, the base on the world's floor)
  // gets no inset on the segments beside it: there the trajectory must come within the
  // inset of it, and the fine check, not the inset, keeps it inside the bound.
  const std::vector<std::vector<ExactBound>> exact = exact_bounds();
  for (std::size_t p = 0; p < data_.points.size(); ++p) {
    const std::vector<ExactBound>& keep = exact[static_cast<std::size_t>(data_.points[p].segment)];
    for (int i = 0; i < r; ++i) {
      const ExactBound e = keep.empty() ? ExactBound{} : keep[static_cast<std::size_t>(i)];
      g_l[p * r + i] = e.lower && std::isfinite(limits.row_lower()[i]) ? limits.row_lower()[i] : lower[i];
      g_u[p * r + i] = e.upper && std::isfinite(limits.row_upper()[i]) ? limits.row_upper()[i] : upper[i];
    }
  }
  const std::size_t first = data_.points.size() * r;
  for (std::size_t v = 0; v < data_.vias.size(); ++v)
    for (int a = 0; a < 3; ++a) g_l[first + 3 * v + a] = g_u[first + 3 * v + a] = data_.vias[v].p_WB[a];
  const int clearance_first = clearance_row_offset(), clearance_count = clearance_rows_count();
  // A clearance row is the smooth minimum of its pairs' margins over their bounds.
  std::fill(g_l + clearance_first, g_l + clearance_first + clearance_count, 0.0);
  std::fill(g_u + clearance_first, g_u + clearance_first + clearance_count, kNoBound);
  return true;
}

bool TimeAllocationNlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                                           Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                                           Ipopt::Number* lambda) {
  if ((init_z || init_lambda) && !warm_start_) return false;
  const int N = data_.segments.segments();
  if (init_x) {
    std::copy_n(data_.T_start.data(), N, x);
    std::copy_n(data_.values_start.data(), n - N, x + N);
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

bool TimeAllocationNlp::get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index,
                                               Ipopt::Number*, bool& use_g_scaling, Ipopt::Index m,
                                               Ipopt::Number* g_scaling) {
  // The objective by its size at the start; each row by its bound's size.
  Eigen::VectorXd p0(data_.segments.segments() + static_cast<Eigen::Index>(data_.values.size()));
  p0 << data_.T_start, data_.values_start;
  const KnotDerivativeSolution start = solve_knot_derivatives(data_.segments, fixed_with_values(data_, p0), data_.free,
                                                              data_.T_start, data_.smoothness_weights, data_.values);
  const double f0 = start.cost + data_.time_weight * data_.T_start.sum();
  obj_scaling = std::isfinite(f0) && f0 > 0.0 ? 10.0 / f0 : 1.0;
  use_x_scaling = false;
  use_g_scaling = true;
  const int r = rows_per_point(), limit_rows = static_cast<int>(data_.points.size()) * r;
  for (int i = 0; i < m; ++i) {
    // The via equalities and the clearance rows in m: to Ipopt's tolerance in metres.
    g_scaling[i] = i >= limit_rows ? 1.0 : 1.0 / std::clamp(data_.limits->row_scale()[i % r], 1e-3, 1e3);
  }
  return true;
}

bool TimeAllocationNlp::update(const double* p) {
  const int N = data_.segments.segments(), n = N + static_cast<int>(data_.values.size());
  if (cached_p_.size() == n && std::equal(p, p + n, cached_p_.data())) return cached_ok_;
  cached_p_ = Eigen::Map<const Eigen::VectorXd>(p, n);
  constraints_ready_ = false;
  knots_ = solve_knot_derivatives(data_.segments, fixed_with_values(data_, cached_p_), data_.free, cached_p_.head(N),
                                  data_.smoothness_weights, data_.values);
  cached_ok_ = knots_.ok && knots_.x.allFinite();
  return cached_ok_;
}

bool TimeAllocationNlp::eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) {
  if (!update(x)) return false;
  obj_value = knots_.cost + data_.time_weight * cached_p_.head(data_.segments.segments()).sum() + travel_cost(nullptr);
  return std::isfinite(obj_value);
}

Eigen::VectorXd TimeAllocationNlp::objective_gradient() const {
  const int N = data_.segments.segments();
  Eigen::VectorXd grad;
  travel_cost(&grad);
  grad += knots_.dcost_dp;
  grad.head(N).array() += data_.time_weight;
  return grad;
}

bool TimeAllocationNlp::eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) {
  if (!update(x)) return false;
  const Eigen::VectorXd grad = objective_gradient();
  std::copy_n(grad.data(), n, grad_f);
  return true;
}

bool TimeAllocationNlp::eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) {
  if (!update(x)) return false;
  if (!constraints_ready_) {
    const FlatSegments& seg = data_.segments;
    const int r = rows_per_point(), np = static_cast<int>(cached_p_.size()), nl = seg.local_variables();
    const int limit_rows = static_cast<int>(data_.points.size()) * r;
    g_.resize(clearance_row_offset() + clearance_rows_count());
    Eigen::Index clearance_row = clearance_row_offset();
    Eigen::VectorXd distances;
    Eigen::MatrixXd d_distances;
    dg_dp_.resize(g_.size(), np);
    Eigen::MatrixXd d_sigma, d_values, dlocal_dp(nl, np);
    Eigen::VectorXd values;
    auto local_sensitivity = [&](int segment) {
      for (int l = 0; l < nl; ++l) dlocal_dp.row(l) = knots_.dx_dp.row(seg.global_index(segment, l));
    };
    for (std::size_t p = 0; p < data_.points.size(); ++p) {
      const CollocationPoint& point = data_.points[p];
      const FlatOutputs sigma = seg.evaluate(knots_.x.data(), point.segment, point.u, &d_sigma);
      const FlatnessJacobian map = flatness_map_with_jacobian(data_.segment_models[point.segment], sigma);
      if (!data_.limits->row_values(map, values, &d_values))
        return cached_ok_ = false;  // a singular point: Ipopt backs off the step
      local_sensitivity(point.segment);
      g_.segment(p * r, r) = values;
      dg_dp_.middleRows(p * r, r).noalias() = d_values * (d_sigma * dlocal_dp);
    }
    for (std::size_t c = 0; data_.checker && c < data_.clearance.per_point.size(); ++c) {
      const CollocationPoint& point = data_.clearance_points[c];
      const auto& pairs = data_.clearance.per_point[c];
      if (pairs.empty()) continue;
      const FlatOutputs sigma = seg.evaluate(knots_.x.data(), point.segment, point.u, &d_sigma);
      const FlatnessJacobian map = flatness_motion_with_jacobian(data_.segment_models[point.segment], sigma);
      // A singular point, or an overlap (no smooth separation): Ipopt backs off the step.
      if (map.value.singularity != Singularity::None ||
          !clearance_rows(*data_.checker, data_.segment_models[point.segment], map, pairs, distances, d_distances))
        return cached_ok_ = false;
      local_sensitivity(point.segment);
      const Eigen::Map<const Eigen::VectorXd> lower(data_.clearance.lower[c].data(),
                                                    static_cast<Eigen::Index>(data_.clearance.lower[c].size()));
      const Eigen::VectorXd margins = distances - lower;
      const Eigen::MatrixXd d_margins = d_distances * (d_sigma * dlocal_dp);
      Eigen::RowVectorXd gradient;
      for (const std::vector<int>& members : data_.clearance.rows[c]) {
        g_[clearance_row] = smooth_minimum(margins, d_margins, members, data_.clearance.smoothing, gradient);
        dg_dp_.row(clearance_row++) = gradient;
      }
    }
    for (std::size_t v = 0; v < data_.vias.size(); ++v) {
      const int segment = data_.vias[v].segment;
      const FlatOutputs sigma = seg.evaluate(knots_.x.data(), segment, 0.0, &d_sigma);
      const FlatnessJacobian map = flatness_map_with_jacobian(data_.segment_models[segment], sigma);
      if (map.value.singularity != Singularity::None) return cached_ok_ = false;
      local_sensitivity(segment);
      const Eigen::Index row = limit_rows + 3 * static_cast<Eigen::Index>(v);
      g_.segment<3>(row) = map.value.p_WB;
      dg_dp_.middleRows(row, 3).noalias() =
          map.jacobian.middleRows(FlatnessJacobian::kPosition, 3) * (d_sigma * dlocal_dp);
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
    for (int s = 0; s < n; ++s, ++e) values[e] = dg_dp_(i, s);
  return true;
}

bool TimeAllocationNlp::eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
                               Ipopt::Index m, const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow,
                               Ipopt::Index* jCol, Ipopt::Number* values) {
  if (!values) {
    for (int i = 0, e = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j, ++e) iRow[e] = i, jCol[e] = j;
    return true;
  }
  std::vector<double> g(static_cast<std::size_t>(m));
  if (!eval_g(n, x, new_x, m, g.data())) return false;
  const Eigen::VectorXd grad_f = objective_gradient();
  const Eigen::Map<const Eigen::VectorXd> p(x, n), l(lambda, m);
  iterate_p_ = p;  // Ipopt's current iterate (for the stall watch)
  if (bfgs_B_.rows() != n) {
    bfgs_B_ = Eigen::MatrixXd::Identity(n, n) * std::max(1e-8, std::abs(obj_factor) * grad_f.norm() / std::max(1.0, p.norm()));
  } else {
    const Eigen::VectorXd s = p - bfgs_p_;
    if (s.norm() > 1e-14 * std::max(1.0, p.norm())) {
      // y with the current multipliers at both points: the Lagrangian's gradient change.
      const Eigen::VectorXd y = obj_factor * (grad_f - bfgs_grad_f_) + (dg_dp_ - bfgs_J_).transpose() * l;
      const Eigen::VectorXd Bs = bfgs_B_ * s;
      const double sBs = s.dot(Bs), sy = s.dot(y);
      // Powell's damping keeps B positive definite where the curvature is negative.
      const double theta = sy >= 0.2 * sBs ? 1.0 : 0.8 * sBs / (sBs - sy);
      const Eigen::VectorXd r = theta * y + (1.0 - theta) * Bs;
      const double sr = s.dot(r);
      if (sBs > 0.0 && sr > 0.0) bfgs_B_ += r * r.transpose() / sr - Bs * Bs.transpose() / sBs;
    }
  }
  bfgs_p_ = p;
  bfgs_grad_f_ = grad_f;
  bfgs_J_ = dg_dp_;
  for (int i = 0, e = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j, ++e) values[e] = bfgs_B_(i, j);
  return true;
}

bool TimeAllocationNlp::intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index, Ipopt::Number obj_value,
                                              Ipopt::Number inf_pr, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                                              Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                                              const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  // Ipopt calls eval_h at the current iterate before this callback; without it (the
  // limited-memory Hessian) there is no iterate to keep and no watch.
  const bool going = stall_watch_.offer(mode == Ipopt::RegularMode ? iterate_p_ : Eigen::VectorXd(), obj_value, inf_pr);
  iterate_p_.resize(0);
  return going;  // false: User_Requested_Stop
}

void TimeAllocationNlp::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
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
