#include "trajectory_program.hpp"

#include "amflat/parallel/parallel_for.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace amflat::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// How far row i's bounds are pulled in: 1e-4 of its half range (of its scale, one-sided).
double bound_inset(const LimitSet& limits, int i) {
  const double lo = limits.row_lower()[i], hi = limits.row_upper()[i];
  return 1e-4 * (std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (hi - lo) : limits.row_scale()[i]);
}

// out = a b c with the cheaper association. A point's rows (a) are 1 to 20, the flat outputs'
// derivatives (b's rows) 18 to 24, the segment's coefficients 37 to 49 and the variables (c's
// columns) a few dozen: (a b) c is up to ten times cheaper for a clearance row, a (b c) for
// some limit points.
template <class Out>
void chain_product(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& c, Eigen::MatrixXd& tmp,
                   Out&& out) {
  const Eigen::Index left = a.rows() * b.cols() * (b.rows() + c.cols());
  const Eigen::Index right = b.rows() * c.cols() * (b.cols() + a.rows());
  if (left <= right) {
    tmp.noalias() = a * b;
    out.noalias() = tmp * c;
  } else {
    tmp.noalias() = b * c;
    out.noalias() = a * tmp;
  }
}

}  // namespace

Eigen::VectorXd fixed_with_values(const ProgramData& d, const Eigen::VectorXd& p) {
  Eigen::VectorXd x = d.x_fixed;
  const int N = d.segments.segments();
  for (std::size_t j = 0; j < d.values.size(); ++j) x[d.values[j]] = p[N + static_cast<Eigen::Index>(j)];
  return x;
}

int TrajectoryProgram::clearance_rows_count() const {
  if (!data_.checker) return 0;
  int rows = 0;
  for (const auto& point_rows : data_.clearance.rows) rows += static_cast<int>(point_rows.size());
  return rows;
}

Eigen::VectorXd TrajectoryProgram::start() const {
  Eigen::VectorXd p(variables());
  p << data_.T_start, data_.values_start;
  return p;
}

void TrajectoryProgram::variable_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  const int N = data_.segments.segments(), n = variables();
  lower.setConstant(n, -kInf);
  upper.setConstant(n, kInf);
  lower.head(N) = data_.T_lower;
  upper.head(N) = data_.T_upper;
  if (data_.values_lower.size() == n - N) lower.tail(n - N) = data_.values_lower;
  if (data_.values_upper.size() == n - N) upper.tail(n - N) = data_.values_upper;
}

std::vector<std::vector<TrajectoryProgram::ExactBound>> TrajectoryProgram::exact_bounds() const {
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
  Eigen::VectorXd x = fixed_with_values(data_, start());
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

void TrajectoryProgram::row_bounds(Eigen::VectorXd& g_l, Eigen::VectorXd& g_u) const {
  g_l.resize(rows());
  g_u.resize(rows());
  const int r = rows_per_point();
  const LimitSet& limits = *data_.limits;
  Eigen::VectorXd lower(r), upper(r);
  for (int i = 0; i < r; ++i) {
    const double lo = limits.row_lower()[i], hi = limits.row_upper()[i], inset = bound_inset(limits, i);
    lower[i] = std::isfinite(lo) ? lo + inset : -kInf;
    upper[i] = std::isfinite(hi) ? hi - inset : kInf;
  }
  // A bound a task point itself touches (a joint at its stop, the base on the world's floor)
  // gets no inset on the segments beside it: there the trajectory must come within the
  // inset of it, and the fine check, not the inset, keeps it inside the bound.
  const std::vector<std::vector<ExactBound>> exact = exact_bounds();
  for (std::size_t p = 0; p < data_.points.size(); ++p) {
    const std::vector<ExactBound>& keep = exact[static_cast<std::size_t>(data_.points[p].segment)];
    for (int i = 0; i < r; ++i) {
      const ExactBound e = keep.empty() ? ExactBound{} : keep[static_cast<std::size_t>(i)];
      const Eigen::Index row = static_cast<Eigen::Index>(p) * r + i;
      g_l[row] = e.lower && std::isfinite(limits.row_lower()[i]) ? limits.row_lower()[i] : lower[i];
      g_u[row] = e.upper && std::isfinite(limits.row_upper()[i]) ? limits.row_upper()[i] : upper[i];
    }
  }
  const Eigen::Index first = via_row_offset();
  for (std::size_t v = 0; v < data_.vias.size(); ++v)
    for (int a = 0; a < 3; ++a) g_l[first + 3 * v + a] = g_u[first + 3 * v + a] = data_.vias[v].p_WB[a];
  // A clearance row is the smooth minimum of its pairs' margins over their bounds.
  g_l.tail(clearance_rows_count()).setZero();
  g_u.tail(clearance_rows_count()).setConstant(kInf);
}

double TrajectoryProgram::objective_scaling() const {
  const KnotDerivativeSolution at_start = solve_knot_derivatives(
      data_.segments, fixed_with_values(data_, start()), data_.free, data_.T_start, data_.smoothness_weights, data_.values);
  const double f0 = at_start.cost + data_.time_weight * data_.T_start.sum();
  return std::isfinite(f0) && f0 > 0.0 ? 10.0 / f0 : 1.0;
}

Eigen::VectorXd TrajectoryProgram::row_scaling() const {
  Eigen::VectorXd scaling = Eigen::VectorXd::Ones(rows());
  const int r = rows_per_point();
  for (int i = 0; i < via_row_offset(); ++i) scaling[i] = 1.0 / std::clamp(data_.limits->row_scale()[i % r], 1e-3, 1e3);
  return scaling;
}

template <class F>
void TrajectoryProgram::each_travel_step(const F& f) const {
  const FlatSegments& seg = data_.segments;
  if (data_.travel_weights.size() != seg.angles()) return;
  for (int i = 0; i + 1 < seg.knots(); ++i)
    for (int a = 0; a < seg.angles(); ++a)
      if (const double w = data_.travel_weights[a]; w != 0.0) f(w, seg.angle_index(i, 0, a), seg.angle_index(i + 1, 0, a));
}

double TrajectoryProgram::travel_cost(const KnotDerivativeSolution& knots, Eigen::VectorXd* grad_p) const {
  const int N = data_.segments.segments();
  if (grad_p) grad_p->setZero(variables());
  Eigen::VectorXd grad_x;
  if (grad_p) grad_x = Eigen::VectorXd::Zero(knots.x.size());
  double cost = 0.0;
  each_travel_step([&](double w, int i0, int i1) {
    const double step = knots.x[i1] - knots.x[i0];
    cost += w * step * step;
    if (grad_p) grad_x[i1] += 2.0 * w * step, grad_x[i0] -= 2.0 * w * step;
  });
  if (grad_p)
    for (std::size_t j = 0; j < data_.values.size(); ++j) (*grad_p)[N + static_cast<Eigen::Index>(j)] = grad_x[data_.values[j]];
  return cost;
}

bool TrajectoryProgram::set_point(const double* p) {
  const int N = data_.segments.segments(), n = variables();
  if (cached_p_.size() == n && std::equal(p, p + n, cached_p_.data())) return cached_ok_;
  cached_p_ = Eigen::Map<const Eigen::VectorXd>(p, n);
  rows_ready_ = values_ready_ = false;
  changed_points_.clear();
  knots_ = solve_knot_derivatives(data_.segments, fixed_with_values(data_, cached_p_), data_.free, cached_p_.head(N),
                                  data_.smoothness_weights, data_.values);
  cached_ok_ = knots_.ok && knots_.x.allFinite();
  return cached_ok_;
}

double TrajectoryProgram::objective() const {
  return knots_.cost + data_.time_weight * cached_p_.head(data_.segments.segments()).sum() + travel_cost(knots_, nullptr);
}

Eigen::VectorXd TrajectoryProgram::gradient_of(const KnotDerivativeSolution& knots) const {
  const int N = data_.segments.segments();
  Eigen::VectorXd grad;
  travel_cost(knots, &grad);
  grad += knots.dcost_dp;
  grad.head(N).array() += data_.time_weight;
  return grad;
}

Eigen::VectorXd TrajectoryProgram::objective_gradient() const { return gradient_of(knots_); }

bool TrajectoryProgram::objective_hessian(const Eigen::VectorXd& p, Eigen::MatrixXd& H) const {
  const FlatSegments& seg = data_.segments;
  const int N = seg.segments();
  const KnotDerivativeSolution knots = solve_knot_derivatives(seg, fixed_with_values(data_, p), data_.free, p.head(N),
                                                              data_.smoothness_weights, data_.values, true);
  if (!knots.ok) return false;
  H = knots.d2cost_dp2;
  // The travel terms are quadratic in the knot angles, which are fixed or values (never F).
  std::vector<int> value_of(static_cast<std::size_t>(knots.x.size()), -1);
  for (std::size_t j = 0; j < data_.values.size(); ++j) value_of[static_cast<std::size_t>(data_.values[j])] = N + static_cast<int>(j);
  each_travel_step([&](double w, int i0, int i1) {
    const int ends[2] = {value_of[static_cast<std::size_t>(i0)], value_of[static_cast<std::size_t>(i1)]};
    for (int u = 0; u < 2; ++u)
      for (int v = 0; v < 2; ++v)
        if (ends[u] >= 0 && ends[v] >= 0) H(ends[u], ends[v]) += (u == v ? 2.0 : -2.0) * w;
  });
  return H.allFinite();
}

int ProgramData::workers(std::size_t items) const {
  // A point's rows cost 5 to 50 us: threads pay off from a few dozen points.
  const int wanted = thread_count(threads, items, 16);
  return checker ? std::min(wanted, 1 + static_cast<int>(checker_copies.size())) : wanted;
}

CollisionChecker& ProgramData::worker_checker(int worker) const {
  return worker == 0 ? *checker : *checker_copies[static_cast<std::size_t>(worker - 1)];
}

namespace {

// The first row of each clearance point's rows (after the via equalities').
std::vector<Eigen::Index> clearance_row_starts(const ClearancePairs& clearance, Eigen::Index first) {
  std::vector<Eigen::Index> starts(clearance.rows.size());
  for (std::size_t c = 0; c < clearance.rows.size(); ++c) {
    starts[c] = first;
    if (!clearance.per_point[c].empty()) first += static_cast<Eigen::Index>(clearance.rows[c].size());
  }
  return starts;
}

}  // namespace

// The points' rows on the workers: limit(item, w, scratch) for each collocation point,
// clearance(c, w, scratch) for each clearance point (only those listed in `only`, and no
// collocation point, where it is given); each body writes its own rows
// and returns false at a singular point or an overlap. Scratch is one per worker (Eigen
// temporaries kept across its points).
template <class Scratch, class Limit, class Clearance>
bool TrajectoryProgram::each_point(const Limit& limit, const Clearance& clearance,
                                   const std::vector<std::size_t>* only) const {
  const std::size_t limit_points = only ? 0 : data_.points.size();
  const std::size_t clearance_points = only ? only->size() : data_.checker ? data_.clearance.per_point.size() : 0;
  const int threads = data_.workers(limit_points + clearance_points);
  std::vector<char> failed(static_cast<std::size_t>(threads), 0);
  std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
  parallel_for_interleaved(limit_points + clearance_points, threads, [&](std::size_t item, int w) {
    if (failed[static_cast<std::size_t>(w)]) return;
    Scratch& mine = scratch[static_cast<std::size_t>(w)];
    const bool ok = item < limit_points ? limit(item, w, mine)
                                        : clearance(only ? (*only)[item - limit_points] : item - limit_points, w, mine);
    if (!ok) failed[static_cast<std::size_t>(w)] = 1;
  });
  return std::find(failed.begin(), failed.end(), 1) == failed.end();
}

void TrajectoryProgram::rows_changed(std::vector<std::size_t> clearance_points) {
  changed_points_.clear();
  if (rows_ready_ && rows_ok_) changed_points_ = std::move(clearance_points);
  rows_ready_ = values_ready_ = false;
}

bool TrajectoryProgram::evaluate_rows() {
  if (!cached_ok_) return false;
  if (rows_ready_) return rows_ok_;
  rows_ready_ = true;
  rows_ok_ = values_ready_ = false;
  const FlatSegments& seg = data_.segments;
  const int r = rows_per_point(), np = static_cast<int>(cached_p_.size()), nl = seg.local_variables();
  const int limit_rows = via_row_offset();
  // After rows_changed at this point: the other rows as they were, moved to their new places.
  const std::vector<std::size_t> changed = std::move(changed_points_);
  changed_points_.clear();
  const std::vector<Eigen::Index> starts = clearance_row_starts(data_.clearance, clearance_row_offset());
  if (!changed.empty()) {
    const Eigen::VectorXd g_old = std::move(g_);
    const Eigen::MatrixXd dg_old = std::move(dg_dp_);
    g_.resize(rows());
    dg_dp_.resize(g_.size(), np);
    const Eigen::Index head = clearance_row_offset();
    g_.head(head) = g_old.head(head);
    dg_dp_.topRows(head) = dg_old.topRows(head);
    std::vector<char> is_changed(starts.size(), 0);
    for (std::size_t c : changed) is_changed[c] = 1;
    for (std::size_t c = 0; c < starts.size(); ++c) {
      if (is_changed[c]) continue;
      const Eigen::Index count = evaluated_starts_[c + 1] - evaluated_starts_[c];
      g_.segment(starts[c], count) = g_old.segment(evaluated_starts_[c], count);
      dg_dp_.middleRows(starts[c], count) = dg_old.middleRows(evaluated_starts_[c], count);
    }
  } else {
    g_.resize(rows());
    dg_dp_.resize(g_.size(), np);
  }
  auto local_sensitivity = [&](int segment, Eigen::MatrixXd& dlocal_dp) {
    dlocal_dp.resize(nl, np);
    for (int l = 0; l < nl; ++l) dlocal_dp.row(l) = knots_.dx_dp.row(seg.global_index(segment, l));
  };
  struct Scratch {
    Eigen::MatrixXd d_sigma, d_values, dlocal_dp, d_distances, d_margins, product;
    Eigen::VectorXd values, distances;
    Eigen::RowVectorXd gradient;
  };
  clearance_poses_.resize(data_.checker ? data_.clearance.per_point.size() : 0);
  const bool ok = each_point<Scratch>(
      [&](std::size_t item, int, Scratch& t) {
        const CollocationPoint& point = data_.points[item];
        const FlatOutputs sigma = seg.evaluate(knots_.x.data(), point.segment, point.u, &t.d_sigma);
        const FlatnessJacobian map = flatness_map_with_jacobian(data_.segment_models[point.segment], sigma);
        if (!data_.limits->row_values(map, t.values, &t.d_values)) return false;  // a singular point
        local_sensitivity(point.segment, t.dlocal_dp);
        const Eigen::Index p = static_cast<Eigen::Index>(item);
        g_.segment(p * r, r) = t.values;
        chain_product(t.d_values, t.d_sigma, t.dlocal_dp, t.product, dg_dp_.middleRows(p * r, r));
        return true;
      },
      [&](std::size_t c, int w, Scratch& t) {
        const CollocationPoint& point = data_.clearance_points[c];
        if (data_.clearance.per_point[c].empty()) {
          // No rows, but its pose for the pairs' update (update_pairs).
          const FlatnessMap m =
              flatness_pose(data_.segment_models[point.segment], seg.evaluate(knots_.x.data(), point.segment, point.u));
          clearance_poses_[c] = m.singularity == Singularity::None ? std::optional(RobotConfiguration{m.p_WB, m.R_WB, m.q})
                                                                  : std::nullopt;
          return true;
        }
        const FlatOutputs sigma = seg.evaluate(knots_.x.data(), point.segment, point.u, &t.d_sigma);
        const FlatnessJacobian map = flatness_pose_with_jacobian(data_.segment_models[point.segment], sigma);
        clearance_poses_[c] = std::nullopt;
        // A singular point, or an overlap (no smooth separation).
        if (map.value.singularity != Singularity::None ||
            !clearance_rows(data_.worker_checker(w), data_.segment_models[point.segment], map,
                            data_.clearance.per_point[c], t.distances, t.d_distances))
          return false;
        local_sensitivity(point.segment, t.dlocal_dp);
        const Eigen::Map<const Eigen::VectorXd> lower(data_.clearance.lower[c].data(),
                                                      static_cast<Eigen::Index>(data_.clearance.lower[c].size()));
        clearance_poses_[c] = RobotConfiguration{map.value.p_WB, map.value.R_WB, map.value.q};
        const Eigen::VectorXd margins = t.distances - lower;
        chain_product(t.d_distances, t.d_sigma, t.dlocal_dp, t.product, t.d_margins);
        Eigen::Index row = starts[c];
        for (const std::vector<int>& members : data_.clearance.rows[c]) {
          g_[row] = smooth_minimum(margins, t.d_margins, members, data_.clearance.smoothing, t.gradient);
          dg_dp_.row(row++) = t.gradient;
        }
        return true;
      },
      changed.empty() ? nullptr : &changed);
  if (!ok) return false;
  evaluated_starts_ = starts;
  evaluated_starts_.push_back(g_.size());
  if (!changed.empty()) {
    rows_ok_ = values_ready_ = values_ok_ = true;
    return true;
  }
  Eigen::MatrixXd d_sigma, dlocal_dp, product;
  for (std::size_t v = 0; v < data_.vias.size(); ++v) {
    const int segment = data_.vias[v].segment;
    const FlatOutputs sigma = seg.evaluate(knots_.x.data(), segment, 0.0, &d_sigma);
    const FlatnessJacobian map = flatness_map_with_jacobian(data_.segment_models[segment], sigma);
    if (map.value.singularity != Singularity::None) return false;
    local_sensitivity(segment, dlocal_dp);
    const Eigen::Index row = limit_rows + 3 * static_cast<Eigen::Index>(v);
    g_.segment<3>(row) = map.value.p_WB;
    chain_product(map.jacobian.middleRows(FlatnessJacobian::kPosition, 3), d_sigma, dlocal_dp, product, dg_dp_.middleRows(row, 3));
  }
  rows_ok_ = true;
  values_ready_ = values_ok_ = true;
  return true;
}

bool TrajectoryProgram::evaluate_row_values() {
  if (!cached_ok_) return false;
  if (values_ready_) return values_ok_;
  changed_points_.clear();  // g_ is rewritten: a later evaluate_rows() evaluates every row
  values_ready_ = true;
  values_ok_ = false;
  const FlatSegments& seg = data_.segments;
  const int r = rows_per_point();
  g_.resize(rows());
  struct Scratch {
    Eigen::VectorXd values, distances;
    FlatnessJacobian map;  // its value alone: LimitSet::row_values reads no Jacobian without one
  };
  const std::vector<Eigen::Index> starts = clearance_row_starts(data_.clearance, clearance_row_offset());
  const bool ok = each_point<Scratch>(
      [&](std::size_t item, int, Scratch& t) {
        const CollocationPoint& point = data_.points[item];
        t.map.value = flatness_map(data_.segment_models[point.segment], seg.evaluate(knots_.x.data(), point.segment, point.u));
        if (!data_.limits->row_values(t.map, t.values, nullptr)) return false;
        g_.segment(static_cast<Eigen::Index>(item) * r, r) = t.values;
        return true;
      },
      [&](std::size_t c, int w, Scratch& t) {
        if (data_.clearance.per_point[c].empty()) return true;
        const CollocationPoint& point = data_.clearance_points[c];
        const FlatnessMap m =
            flatness_pose(data_.segment_models[point.segment], seg.evaluate(knots_.x.data(), point.segment, point.u));
        if (m.singularity != Singularity::None ||
            !clearance_values(data_.worker_checker(w), m, data_.clearance.per_point[c], t.distances))
          return false;
        const Eigen::Map<const Eigen::VectorXd> lower(data_.clearance.lower[c].data(),
                                                      static_cast<Eigen::Index>(data_.clearance.lower[c].size()));
        const Eigen::VectorXd margins = t.distances - lower;
        Eigen::Index row = starts[c];
        for (const std::vector<int>& members : data_.clearance.rows[c])
          g_[row++] = smooth_minimum(margins, members, data_.clearance.smoothing);
        return true;
      });
  if (!ok) return false;
  for (std::size_t v = 0; v < data_.vias.size(); ++v) {
    const int segment = data_.vias[v].segment;
    const FlatnessMap m = flatness_map(data_.segment_models[segment], seg.evaluate(knots_.x.data(), segment, 0.0));
    if (m.singularity != Singularity::None) return false;
    g_.segment<3>(via_row_offset() + 3 * static_cast<Eigen::Index>(v)) = m.p_WB;
  }
  values_ok_ = true;
  return true;
}

}  // namespace amflat::detail
