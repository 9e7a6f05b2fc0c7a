#include "amflat/optimization/trajectory_optimizer.hpp"

#include "flat_segments.hpp"
#include "knot_derivatives.hpp"
#include "ipopt_program.hpp"
#include "sqp_solver.hpp"
#include "trajectory_program.hpp"

#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/parallel/parallel_for.hpp"

#include <limits>
#include <numeric>

#include <coin/IpIpoptApplication.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <locale>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

constexpr double kInfinity = 1e19;  // Ipopt's "no bound"

// CoM of the hover configuration of a knot with the given payload.
Eigen::Vector3d hover_com(Model& model, const TrajectoryKnot& knot, double payload) {
  set_payload_mass(model, payload);
  TaskPoint point;
  point.xyz_W = knot.p_WB;
  point.yaw = knot.yaw;
  point.q = knot.q;
  return system_com_W(model, hover_state(point));
}

void validate(const Scene& scene, const std::vector<TrajectoryKnot>& knots, const OptimizerOptions& o) {
  if (knots.size() < 2) throw std::invalid_argument("a trajectory needs at least 2 knots");
  if (!knots.front().rest || !knots.back().rest) throw std::invalid_argument("the first and last knots must be rests");
  for (std::size_t i = 0; i < knots.size(); ++i) {
    const TrajectoryKnot& k = knots[i];
    if (k.q.size() != scene.robot.dof())
      throw std::invalid_argument("knot " + std::to_string(i) + " has " + std::to_string(k.q.size()) + " joint angles, the arm " +
                                  std::to_string(scene.robot.dof()));
    if (!k.p_WB.allFinite() || !std::isfinite(k.yaw) || !k.q.allFinite())
      throw std::invalid_argument("knot " + std::to_string(i) + " is not finite");
    if (i > 0 && i + 1 < knots.size() && k.payload != knots[i - 1].payload && !k.rest)
      throw std::invalid_argument("knot " + std::to_string(i) + ": a payload change needs a rest knot");
  }
  if (knots.back().payload != knots[knots.size() - 2].payload)
    throw std::invalid_argument("the last knot changes the payload: the trajectory ends before it takes effect");
  validate_optimizer_options(o);
}

std::string option_value(double v) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << v;
  return s.str();
}

}  // namespace

void validate_optimizer_options(const OptimizerOptions& o) {
  if (o.objective != "smooth" && o.objective != "time")
    throw std::invalid_argument("objective must be smooth or time, not " + o.objective);
  if (o.hessian != "bfgs" && o.hessian != "limited-memory")
    throw std::invalid_argument("hessian must be bfgs or limited-memory, not " + o.hessian);
  if (o.solver != "auto" && o.solver != "sqp" && o.solver != "ipopt")
    throw std::invalid_argument("solver must be auto, sqp or ipopt, not " + o.solver);
  if (!(o.time_weight >= 0.0 && o.time_weight <= kMaxTimeWeight))
    throw std::invalid_argument("time_weight must be in [0, " + option_value(kMaxTimeWeight) + "], got " +
                                option_value(o.time_weight));
  validate_reserves(o.reserves);
  if (!(o.min_segment_time > 0.0 && o.max_segment_time > o.min_segment_time && std::isfinite(o.max_segment_time)) ||
      o.collocation_per_segment < 2 || !(o.check_dt > 0.0) || o.max_refinements < 0 || o.max_iterations < 1 || o.threads < 0 ||
      !(o.max_solve_time > 0.0))
    throw std::invalid_argument("optimizer options out of range (segment times, collocation, check_dt, iterations)");
  if (!(o.clearance_horizon >= 0.0 && o.clearance_spacing > 0.0 && o.clearance_margin >= 0.0 &&
        o.clearance_smoothing > 0.0 && std::isfinite(o.clearance_horizon + o.clearance_spacing + o.clearance_margin +
                                                     o.clearance_smoothing)))
    throw std::invalid_argument("clearance options out of range (horizon, spacing, margin, smoothing)");
}

namespace {

// Peak |x'| and |x''| of the unit rest-to-rest Hermite move (value 0 -> 1, derivatives zero).
std::pair<double, double> unit_move_peaks() {
  const HermiteBasis basis(detail::kComOrder);
  double rate = 0.0, acceleration = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double u = i / 1000.0;
    rate = std::max(rate, std::abs(basis.derivative(u, 1)[basis.index(1, 0)]));
    acceleration = std::max(acceleration, std::abs(basis.derivative(u, 2)[basis.index(1, 0)]));
  }
  return {rate, acceleration};
}

struct Problem {
  detail::ProgramData data;
  std::vector<double> knot_payloads;
  std::shared_ptr<const LimitSet> limits;  // data.limits points here
};

}  // namespace

double knot_motion(const TrajectoryKnot& a, const TrajectoryKnot& b, double reach) {
  return (b.p_WB - a.p_WB).norm() + reach * (std::abs(b.yaw - a.yaw) + (b.q - a.q).lpNorm<1>());
}

namespace {

// A knot the optimizer may move: a planner waypoint, neither a task point nor a rest.
bool free_knot(const std::vector<TrajectoryKnot>& knots, std::size_t i, const OptimizerOptions& o) {
  return o.shape_path && i > 0 && i + 1 < knots.size() && !knots[i].exact && !knots[i].rest;
}

// The (part, obstacle) pairs of each segment: those near either end's hover configuration,
// within the clearance, the horizon, half the segment's motion and a free end's move.
detail::ClearancePairs clearance_pairs(const Scene& scene, CollisionChecker& checker,
                                       const std::vector<TrajectoryKnot>& knots, const OptimizerOptions& o) {
  detail::ClearancePairs out;
  out.clearance = scene.world.clearance + o.clearance_margin;
  out.self_clearance = o.clearance_margin;
  out.smoothing = o.clearance_smoothing;
  const double reach = robot_reach(scene, checker.model());
  const int parts = 1 + checker.model().dof();
  for (std::size_t s = 0; s + 1 < knots.size(); ++s) {
    const TrajectoryKnot &a = knots[s], &b = knots[s + 1];
    const double travel = knot_motion(a, b, reach);
    const bool moves = free_knot(knots, s, o) || free_knot(knots, s + 1, o);
    const double radius = scene.world.clearance + o.clearance_horizon + 0.5 * travel +
                          (moves ? std::sqrt(3.0) * o.knot_move + reach * o.knot_yaw_move : 0.0);
    std::vector<detail::PartObstacle> pairs;
    for (const TrajectoryKnot* end : {&a, &b}) {
      const RobotConfiguration x = hover_configuration(end->p_WB, end->yaw, end->q);
      for (int part = 0; part < parts; ++part)
        for (int obstacle : checker.obstacles_near(x, part, radius))
          if (std::find(pairs.begin(), pairs.end(), detail::PartObstacle{part, obstacle, false}) == pairs.end())
            pairs.push_back({part, obstacle, false});
    }
    // The arm against itself where a moved knot or the segment's own joint motion can fold it.
    if (moves || (b.q - a.q).lpNorm<1>() > 0.0) {
      const std::vector<detail::PartObstacle> self = checker.self_pairs();
      pairs.insert(pairs.end(), self.begin(), self.end());
    }
    out.per_segment.push_back(std::move(pairs));
  }
  return out;
}

Problem build_problem(const Scene& scene, const std::vector<TrajectoryKnot>& knots, const OptimizerOptions& o,
                      CollisionChecker* checker) {
  Model model = make_model(scene);
  const int k = model.dof(), n_knots = static_cast<int>(knots.size());
  std::vector<Eigen::Vector3d> jumps(n_knots, Eigen::Vector3d::Zero()), c_before(n_knots);
  std::vector<double> knot_payloads;
  for (int i = 0; i < n_knots; ++i) {
    c_before[i] = hover_com(model, knots[i], i == 0 ? knots[i].payload : knots[i - 1].payload);
    jumps[i] = hover_com(model, knots[i], knots[i].payload) - c_before[i];
    knot_payloads.push_back(knots[i].payload);
  }
  Problem problem{detail::ProgramData(detail::FlatSegments(k, jumps)), knot_payloads,
                  std::make_shared<const LimitSet>(scene, o.reserves)};
  detail::ProgramData& d = problem.data;
  const detail::FlatSegments& seg = d.segments;
  for (int s = 0; s + 1 < n_knots; ++s) {
    set_payload_mass(model, knots[s].payload);
    d.segment_models.push_back(model);
  }
  d.x_fixed = Eigen::VectorXd::Zero(seg.variables());
  d.free.assign(seg.variables(), false);
  for (int i = 0; i < n_knots; ++i) {
    for (int a = 0; a < 3; ++a) {
      d.x_fixed[seg.com_index(i, 0, a)] = c_before[i][a];
      for (int j = 1; j <= detail::kComOrder; ++j) d.free[seg.com_index(i, j, a)] = !knots[i].rest;
    }
    for (int a = 0; a < seg.angles(); ++a) {
      d.x_fixed[seg.angle_index(i, 0, a)] = a == 0 ? knots[i].yaw : knots[i].q[a - 1];
      for (int j = 1; j <= detail::kAngleOrder; ++j) d.free[seg.angle_index(i, j, a)] = !knots[i].rest;
    }
  }
  std::vector<double> lower, upper;
  // A task point passed moving: its base origin, not its level hover's CoM, is what the
  // trajectory must pass, so its CoM is a variable and the base origin an equality.
  for (int i = 1; i + 1 < n_knots; ++i) {
    if (!knots[i].exact || knots[i].rest) continue;
    for (int a = 0; a < 3; ++a) d.values.push_back(seg.com_index(i, 0, a)), lower.push_back(-kInfinity), upper.push_back(kInfinity);
    d.vias.push_back({i, knots[i].p_WB});
  }
  for (int i = 1; i + 1 < n_knots; ++i) {
    if (!free_knot(knots, static_cast<std::size_t>(i), o)) continue;
    // Within knot_move, and within 0.3 of the distance to either neighbour: two neighbours
    // moving towards each other keep 0.4 of it, and no segment collapses (a knot slid onto
    // the goal leaves a segment of a few centimetres whose derivatives the file cannot sample).
    auto com_of = [&](int knot) { return Eigen::Vector3d(d.x_fixed.data() + seg.com_index(knot, 0, 0)); };
    const double spacing = std::min((com_of(i) - com_of(i - 1)).norm(), (com_of(i + 1) - com_of(i)).norm());
    const double move = std::min(o.knot_move, 0.3 * spacing / std::sqrt(3.0));
    // And within the world's bounds for the base origin, at the knot's hover offset of the CoM.
    for (int a = 0; a < 3; ++a) {
      const double c = d.x_fixed[seg.com_index(i, 0, a)], offset = c - knots[static_cast<std::size_t>(i)].p_WB[a];
      const double lo = std::max(c - move, scene.world.bounds_min[a] + offset);
      const double hi = std::min(c + move, scene.world.bounds_max[a] + offset);
      d.values.push_back(seg.com_index(i, 0, a)), lower.push_back(std::min(lo, c)), upper.push_back(std::max(hi, c));
    }
    d.values.push_back(seg.angle_index(i, 0, 0));
    lower.push_back(knots[i].yaw - o.knot_yaw_move), upper.push_back(knots[i].yaw + o.knot_yaw_move);
    for (int j = 0; j < k; ++j) {
      const JointLimits& limit = model.joints[static_cast<std::size_t>(j)].limits;
      d.values.push_back(seg.angle_index(i, 0, 1 + j));
      lower.push_back(std::min(limit.q_min, knots[i].q[j])), upper.push_back(std::max(limit.q_max, knots[i].q[j]));
    }
  }
  d.values_start.resize(static_cast<Eigen::Index>(d.values.size()));
  for (std::size_t j = 0; j < d.values.size(); ++j) d.values_start[static_cast<Eigen::Index>(j)] = d.x_fixed[d.values[j]];
  d.values_lower = Eigen::Map<const Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  d.values_upper = Eigen::Map<const Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
  d.travel_weights = Eigen::VectorXd::Constant(seg.angles(), o.joint_travel_weight);
  d.travel_weights[0] = o.yaw_travel_weight;
  if (checker && checker->obstacle_count() > 0) {
    d.checker = checker;
    d.clearance = clearance_pairs(scene, *checker, knots, o);
  }
  d.T_lower = Eigen::VectorXd::Constant(seg.segments(), o.min_segment_time);
  d.T_upper = Eigen::VectorXd::Constant(seg.segments(), o.max_segment_time);
  d.limits = problem.limits.get();
  const bool minimum_time = o.objective == "time";
  const double smooth = minimum_time ? o.time_regularization : 1.0;
  d.smoothness_weights = smooth * Eigen::Vector3d(o.snap_weight, o.yaw_jerk_weight, o.joint_jerk_weight);
  d.time_weight = minimum_time ? 1.0 : o.time_weight;
  // Chebyshev-Lobatto points: denser near the knots, where the inputs change fastest. A
  // segment's start repeats the previous segment's end (C4), except where the payload
  // changes: the same rows twice would make the constraint Jacobian rank-deficient.
  for (int s = 0; s < seg.segments(); ++s)
    for (int i = 0; i < o.collocation_per_segment; ++i) {
      if (i == 0 && s > 0 && knots[s].payload == knots[s - 1].payload) continue;
      d.points.push_back({s, 0.5 * (1.0 - std::cos(M_PI * i / (o.collocation_per_segment - 1)))});
    }
  return problem;
}

// The knot derivatives at p = [durations, values].
detail::KnotDerivativeSolution solve_at(const detail::ProgramData& d, const Eigen::VectorXd& p) {
  return detail::solve_knot_derivatives(d.segments, detail::fixed_with_values(d, p), d.free,
                                        p.head(d.segments.segments()), d.smoothness_weights, d.values);
}

// The via equalities met to 1e-10 m by Newton steps on the values, the durations held (after
// Ipopt, whose tolerance is looser, and after a uniform stretch). False when they do not meet.
bool hold_vias(const detail::ProgramData& d, Eigen::VectorXd& p) {
  if (d.vias.empty()) return true;
  detail::TrajectoryProgram program(d);
  // The vias' rows and their CoM values (the first values).
  const int N = d.segments.segments(), nv = 3 * static_cast<int>(d.vias.size()), first = program.via_row_offset();
  auto residual_at = [&](Eigen::VectorXd& residual) {
    if (!program.set_point(p.data()) || !program.evaluate_rows()) return false;
    residual.resize(nv);
    for (std::size_t v = 0; v < d.vias.size(); ++v)
      for (int a = 0; a < 3; ++a) residual[3 * v + a] = program.row_values()[first + 3 * v + a] - d.vias[v].p_WB[a];
    return true;
  };
  Eigen::VectorXd residual;
  for (int iteration = 0; iteration < 8; ++iteration) {
    if (!residual_at(residual)) return false;
    if (residual.lpNorm<Eigen::Infinity>() <= 1e-10) return true;
    // Rows: the equalities; columns: the via values.
    const Eigen::MatrixXd Jv = program.row_jacobian().block(first, N, nv, nv);
    p.segment(N, nv) -= Jv.colPivHouseholderQr().solve(residual);
  }
  return residual_at(residual) && residual.lpNorm<Eigen::Infinity>() <= 1e-9;
}

// The fine check: every limit along the whole trajectory, at the times the audit samples a
// plan's file (multiples of dt, and the end) and at every knot.
struct FineCheck {
  std::vector<BoundViolation> violations;
  BoundViolation tightest;
  std::vector<detail::CollocationPoint> worst_points;  // per violated (segment, limit)
};

FineCheck fine_check(const detail::ProgramData& d, const Eigen::VectorXd& x, double dt, int threads) {
  const detail::FlatSegments& seg = d.segments;
  const LimitSet& limits = *d.limits;
  const int n = static_cast<int>(limits.limits().size());
  FineCheck check;
  bool singular = false;
  std::vector<BoundViolation> worst(static_cast<std::size_t>(n));
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  std::vector<double> starts(1, 0.0);
  for (int s = 0; s < seg.segments(); ++s) starts.push_back(starts.back() + x[seg.duration_index(s)]);
  const double end = starts.back();
  const long steps = uniform_steps(end, dt);
  const double step = end / static_cast<double>(steps);  // the audit's and the file's grid
  // The trajectory's own polynomials, evaluated as the audit evaluates them (the payloads
  // are the segment models').
  const PolynomialFlatTrajectory trajectory =
      seg.trajectory(x.data(), std::vector<double>(static_cast<std::size_t>(seg.segments()) + 1, 0.0));
  // Each segment's samples on the grid, and both of its ends.
  std::vector<std::pair<int, double>> samples;
  samples.reserve(static_cast<std::size_t>(steps) + 2 * static_cast<std::size_t>(seg.segments()));
  for (int s = 0; s < seg.segments(); ++s) {
    const double t0 = starts[s], T = x[seg.duration_index(s)];
    samples.emplace_back(s, t0);
    for (long i = static_cast<long>(std::ceil(t0 / step)); i < steps && static_cast<double>(i) * step < t0 + T; ++i)
      if (static_cast<double>(i) * step > t0) samples.emplace_back(s, static_cast<double>(i) * step);
    samples.emplace_back(s, t0 + T);
  }
  // The limits' values at every sample (on threads), then the worst of each in sample order.
  Eigen::MatrixXd values(n, static_cast<Eigen::Index>(samples.size()));
  std::vector<char> regular(samples.size(), 1);
  parallel_for(samples.size(), thread_count(threads, samples.size()), [&](std::size_t begin, std::size_t stop, int) {
    Eigen::VectorXd v;
    for (std::size_t i = begin; i < stop; ++i) {
      const auto [s, t] = samples[i];
      const FlatnessMap map = flatness_map(d.segment_models[s], trajectory.at(s, t));
      if (map.singularity != Singularity::None) {
        regular[i] = 0;
        continue;
      }
      limits.evaluate(limit_sample(map), true, v);
      values.col(static_cast<Eigen::Index>(i)) = v;
    }
  });
  std::vector<double> segment_excess, segment_u;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto [s, t] = samples[i];
    if (i == 0 || samples[i - 1].first != s) segment_excess.assign(static_cast<std::size_t>(n), 0.0), segment_u = segment_excess;
    const double t0 = starts[s], T = x[seg.duration_index(s)];
    const double u = std::clamp((t - t0) / T, 0.0, 1.0);
    if (!regular[i]) {
      // Free fall or a tilt of pi/2: no bound means anything there (a singular collocation
      // point would stop the solver at its start, so none is added).
      if (!singular) check.violations.push_back({"singularity", {}, 0.0, 0.0, t, kInfinity, -kInfinity});
      singular = true;
    } else {
      for (int l = 0; l < n; ++l) {
        const std::size_t li = static_cast<std::size_t>(l);
        const Limit& limit = limits.limits()[li];
        const double value = values(l, static_cast<Eigen::Index>(i));
        const double margin = limits.margin(l, value, true);
        const double slack = margin / limit.scale;
        if (!seen[li] || slack < worst[li].slack) {
          seen[li] = true;
          worst[li] = {limit.name, limit.id, value, limits.signed_bound(l, value, true), t, std::max(0.0, -margin), slack};
        }
        // The NLP's bounds are inset by 1e-4 of the half range: anything beyond the bound
        // itself is a miss between collocation points.
        if (-margin > limits.tolerance(l, true) && -margin > segment_excess[li]) {
          segment_excess[li] = -margin;
          segment_u[li] = u;
        }
      }
    }
    if (i + 1 == samples.size() || samples[i + 1].first != s)
      for (int l = 0; l < n; ++l)
        if (segment_excess[static_cast<std::size_t>(l)] > 0.0) check.worst_points.push_back({s, segment_u[static_cast<std::size_t>(l)]});
  }
  int tightest = -1;
  for (int l = 0; l < n; ++l) {
    const BoundViolation& w = worst[static_cast<std::size_t>(l)];
    if (!seen[static_cast<std::size_t>(l)]) continue;
    if (w.excess > limits.tolerance(l, true)) check.violations.push_back(w);
    // The tightest among the limits of the robot (the world bounds are not).
    const LimitKind kind = limits.limits()[static_cast<std::size_t>(l)].id.kind;
    if (is_world_limit(kind)) continue;
    if (tightest < 0 || w.slack < worst[static_cast<std::size_t>(tightest)].slack) tightest = l;
  }
  if (tightest >= 0) check.tightest = worst[static_cast<std::size_t>(tightest)];
  return check;
}

// Each clearance point's pairs: the obstacles within `radius` of each robot part where the
// start trajectory has it. A pair that overlaps (or touches) there has no smooth separation
// and would stop Ipopt at its first evaluation: its row uses the part's core instead
// (conservative, smooth through the overlap); where even the core overlaps, the pair is left
// out and the caller's check of the motion refines the knots there. Returns how many pairs
// went to their cores or were left out.
// Clearance points no farther apart than clearance_spacing of the start trajectory's motion
// (base travel plus reach times the attitude and joint travel, through the flatness map), so
// that an obstacle cannot slip between two of them: equal steps of that motion, not of time
// (a segment from rest moves 2.5 times its mean speed in its middle), on each segment with
// candidate pairs. Before the caller's points.
void place_clearance_points(detail::ProgramData& d, const detail::KnotDerivativeSolution& start, double reach,
                            double spacing) {
  if (!start.ok) return;
  constexpr int kSamples = 200;
  std::vector<int> sampled;  // the segments with candidate pairs
  for (int s = 0; s < d.segments.segments(); ++s)
    if (!d.clearance.per_segment[static_cast<std::size_t>(s)].empty()) sampled.push_back(s);
  // Their poses at u = i / kSamples, on threads.
  std::vector<FlatnessMap> poses(sampled.size() * (kSamples + 1));
  parallel_for(poses.size(), thread_count(d.threads, poses.size(), 256), [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i) {
      const int s = sampled[i / (kSamples + 1)];
      const double u = static_cast<double>(i % (kSamples + 1)) / kSamples;
      poses[i] = flatness_pose(d.segment_models[s], d.segments.evaluate(start.x.data(), s, u));
    }
  });
  std::vector<detail::CollocationPoint> points;
  for (std::size_t k = 0; k < sampled.size(); ++k) {
    const int s = sampled[k];
    std::vector<double> motion(1, 0.0);  // cumulative, at u = i / kSamples
    for (int i = 1; i <= kSamples; ++i) {
      const std::size_t at = k * (kSamples + 1) + static_cast<std::size_t>(i);
      const FlatnessMap &m = poses[at], &last = poses[at - 1];
      const bool singular = m.singularity != Singularity::None || last.singularity != Singularity::None;
      const double step = singular ? spacing
                                   : (m.p_WB - last.p_WB).norm() +
                                         reach * ((m.rpy - last.rpy).lpNorm<1>() + (m.q - last.q).lpNorm<1>());
      motion.push_back(motion.back() + step);
    }
    const int count = std::clamp(static_cast<int>(std::ceil(motion.back() / spacing)) + 1, 2, 400);
    for (int j = 0; j < count; ++j) {
      const double target = motion.back() * j / (count - 1);
      const auto it = std::lower_bound(motion.begin(), motion.end(), target);
      const int i = std::clamp(static_cast<int>(it - motion.begin()), 0, kSamples);
      // Linear within the sample interval that reaches the target.
      double u = static_cast<double>(i) / kSamples;
      if (i > 0 && motion[i] > motion[i - 1])
        u -= (motion[i] - target) / (motion[i] - motion[i - 1]) / kSamples;
      points.push_back({s, j == 0 ? 0.0 : j == count - 1 ? 1.0 : std::clamp(u, 0.0, 1.0)});
    }
  }
  d.clearance_points.insert(d.clearance_points.begin(), points.begin(), points.end());
}

// Point c's rows from its pairs: one per part against the obstacles, one per self pair.
void group_rows(detail::ClearancePairs& clearance, std::size_t c, int parts) {
  std::vector<std::vector<int>> by_part(static_cast<std::size_t>(parts));
  const std::vector<detail::PartObstacle>& pairs = clearance.per_point[c];
  clearance.rows[c].clear();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (pairs[i].obstacle < 0) clearance.rows[c].push_back({static_cast<int>(i)});
    else by_part[static_cast<std::size_t>(pairs[i].part)].push_back(static_cast<int>(i));
  }
  for (std::vector<int>& members : by_part)
    if (!members.empty()) clearance.rows[c].push_back(std::move(members));
}

// Point c's pairs: those within `radius` at x (select_point_pairs, below; update_pairs),
// measured with `checker`, and its rows. The pairs it had stay as they were (bound, core),
// also beyond the radius: the rows only grow, so that a solve does not cycle between adding
// and dropping an obstacle it passes close to and away from (and a pair beyond the radius
// adds nothing to its part's smooth minimum: exp(-horizon / smoothing) of it). Returns how
// many went to their cores or were left out.
int point_pairs(detail::ProgramData& d, CollisionChecker& checker, std::size_t c, const RobotConfiguration& x,
                double radius, std::vector<ClosestPair>& closest) {
  int dropped = 0;
  const int parts = 1 + checker.model().dof();
  std::vector<detail::PartObstacle>& pairs = d.clearance.per_point[c];
  std::vector<double>& lower = d.clearance.lower[c];
  const std::vector<detail::PartObstacle> kept = pairs;
  d.clearance.picked_at[c] = x;
  // The candidates, each as itself and as its core (which stands for it where it overlaps).
  std::vector<std::pair<detail::PartObstacle, detail::PartObstacle>> candidates;
  const detail::CollocationPoint& point = d.clearance_points[c];
  for (const detail::PartObstacle& pair : d.clearance.per_segment[static_cast<std::size_t>(point.segment)])
    if (pair.obstacle < 0)
      candidates.push_back({pair, {std::max(pair.part, pair.other_part), -1, true, std::min(pair.part, pair.other_part)}});
  for (int obstacle : checker.obstacles_near(x, 0, radius)) candidates.push_back({{0, obstacle, false}, {0, obstacle, true}});
  // Links by their covering spheres, each a smooth row.
  for (int link = 1; link < parts; ++link)
    for (int sphere = 0; sphere < checker.sphere_count(link); ++sphere)
      for (int obstacle : checker.obstacles_near(x, link, radius, sphere))
        candidates.push_back({{link, obstacle, false, -1, sphere}, {link, obstacle, true}});
  auto among = [](const std::vector<detail::PartObstacle>& list, const detail::PartObstacle& pair) {
    return std::find(list.begin(), list.end(), pair) != list.end();
  };
  auto apart = [&](const detail::PartObstacle& pair) {
    return checker.pair_separations(x, {pair}, closest) && closest[0].distance > 0.0;
  };
  for (const auto& [pair, core] : candidates) {
    if (among(kept, pair) || among(kept, core)) continue;
    const bool self = pair.obstacle < 0;
    if (!apart(pair)) {
      // An overlap stands for the core: a self pair's is the later link's axis grown by its
      // radius against the other part, smooth through the overlap while the axis is clear,
      // and must come out to the self clearance (a re-solve where the motion check found the
      // arm touching itself starts there); an obstacle pair's, the part's core.
      ++dropped;
      if (among(pairs, core) || !checker.pair_separations(x, {core}, closest)) continue;
      pairs.push_back(core);
      lower.push_back(self ? d.clearance.self_clearance : d.clearance.clearance);
      continue;
    }
    if (!self) {
      if (among(pairs, pair)) continue;
      pairs.push_back(pair);
      lower.push_back(d.clearance.clearance);
    } else if (closest[0].distance < radius) {
      pairs.push_back(pair);
      lower.push_back(std::min(d.clearance.self_clearance, 0.5 * closest[0].distance));
    }
  }
  group_rows(d.clearance, c, parts);
  return dropped;
}

int select_point_pairs(detail::ProgramData& d, const detail::KnotDerivativeSolution& start, double radius) {
  d.clearance.per_point.assign(d.clearance_points.size(), {});
  d.clearance.lower.assign(d.clearance_points.size(), {});
  d.clearance.rows.assign(d.clearance_points.size(), {});
  d.clearance.picked_at.assign(d.clearance_points.size(), std::nullopt);
  if (!start.ok) return 0;
  // Interleaved, each worker with its checker: points near many obstacles come in runs.
  const std::size_t count = d.clearance_points.size();
  const int threads = d.workers(count);
  std::vector<int> dropped(static_cast<std::size_t>(threads), 0);
  std::vector<std::vector<ClosestPair>> closest(static_cast<std::size_t>(threads));
  parallel_for_interleaved(count, threads, [&](std::size_t c, int w) {
    const detail::CollocationPoint& point = d.clearance_points[c];
    const FlatnessMap map =
        flatness_pose(d.segment_models[point.segment], d.segments.evaluate(start.x.data(), point.segment, point.u));
    if (map.singularity != Singularity::None) return;
    const std::size_t k = static_cast<std::size_t>(w);
    dropped[k] += point_pairs(d, d.worker_checker(w), c, {map.p_WB, map.R_WB, map.q}, radius, closest[k]);
  });
  return std::accumulate(dropped.begin(), dropped.end(), 0);
}

// A Verlet list's update at the poses of a solve's iterate (TrajectoryProgram::
// clearance_poses): each clearance point whose parts may have moved more than `skin`
// (CollisionChecker::max_part_displacement) from where its pairs were picked gets the pairs
// within `radius` there as well. An obstacle beyond the pick's radius there is still beyond
// radius - skin, clear of the rows' bound while skin <= clearance_horizon - clearance_margin;
// past that, the solve would run into an obstacle it has no row for (forest: 0.3 m deep,
// found only by the motion check after the solve, and a second solve). The pairs picked
// before stay (the solve has their multipliers and curvature): the rows only grow. Returns
// the points that got a pair; `dropped` counts the pairs that went to their cores or were
// left out.
std::vector<std::size_t> update_pairs(detail::ProgramData& d, const std::vector<std::optional<RobotConfiguration>>& poses, double radius,
                  double skin, int& dropped) {
  detail::ClearancePairs& clearance = d.clearance;
  const std::size_t count = std::min(poses.size(), d.clearance_points.size());
  const int threads = d.workers(count);
  std::vector<char> changed(count, 0);
  std::vector<int> dropped_by(static_cast<std::size_t>(threads), 0);
  std::vector<std::vector<ClosestPair>> closest(static_cast<std::size_t>(threads));
  parallel_for_interleaved(count, threads, [&](std::size_t c, int w) {
    if (!poses[c]) return;
    CollisionChecker& checker = d.worker_checker(w);
    const std::optional<RobotConfiguration>& picked = clearance.picked_at[c];
    if (picked && checker.max_part_displacement(*picked, *poses[c]) <= skin) return;
    const std::size_t before = clearance.per_point[c].size();  // point_pairs only appends
    dropped_by[static_cast<std::size_t>(w)] += point_pairs(d, checker, c, *poses[c], radius, closest[static_cast<std::size_t>(w)]);
    changed[c] = clearance.per_point[c].size() != before;
  });
  dropped += std::accumulate(dropped_by.begin(), dropped_by.end(), 0);
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < count; ++c)
    if (changed[c]) out.push_back(c);
  return out;
}

std::string status_name(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt_Error_" + std::to_string(static_cast<int>(status));
  }
}

bool solved(Ipopt::ApplicationReturnStatus status) {
  return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
}

// A re-solve starts from the last solution and its multipliers,
// pushed off their bounds only slightly: it resumes near the optimum instead of at the
// barrier's start (about half the iterations of a cold re-solve on corridor).
void set_warm_start(Ipopt::IpoptApplication& app) {
  auto options = app.Options();
  options->SetStringValue("warm_start_init_point", "yes");
  for (const char* push : {"warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                           "warm_start_slack_bound_frac", "warm_start_mult_bound_push"})
    options->SetNumericValue(push, 1e-4);
}

// The warm start's row multipliers at this problem's points where they match one of its
// points (same segment and normalized time), zero elsewhere; the duration bounds' at zero
// (inactive; Ipopt pushes them off it). False when none matched (or there is none).
bool matched_multipliers(const detail::ProgramData& d, const SolverWarmStart& warm,
                         detail::ProgramMultipliers& out) {
  const int r = d.limits->rows();
  if (warm.row_multipliers.size() < static_cast<Eigen::Index>(warm.points.size()) * r) return false;
  std::map<std::pair<int, double>, Eigen::Index> index;
  for (std::size_t i = 0; i < warm.points.size(); ++i) index.emplace(warm.points[i], static_cast<Eigen::Index>(i));
  // The via equalities' and the clearance rows' multipliers start at zero (their rows follow
  // the points').
  out.lambda = Eigen::VectorXd::Zero(detail::TrajectoryProgram(d).rows());
  out.z_L = out.z_U = Eigen::VectorXd::Zero(d.segments.segments() + static_cast<Eigen::Index>(d.values.size()));  // inactive
  bool any = false;
  for (std::size_t p = 0; p < d.points.size(); ++p) {
    const auto found = index.find({d.points[p].segment, d.points[p].u});
    if (found == index.end()) continue;
    out.lambda.segment(static_cast<Eigen::Index>(p) * r, r) = warm.row_multipliers.segment(found->second * r, r);
    any = true;
  }
  return any;
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const OptimizerOptions& o) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto options = app->Options();
  // "exact" is the NLP's own dense BFGS (eval_h): with few variables it costs one small dense
  // matrix, where Ipopt's limited-memory update costs extra backsolves per iteration.
  options->SetStringValue("hessian_approximation", o.hessian == "bfgs" ? "exact" : "limited-memory");
  options->SetStringValue("mu_strategy", "adaptive");
  options->SetNumericValue("tol", o.tolerance);
  options->SetNumericValue("acceptable_tol", 1e-3);
  options->SetNumericValue("constr_viol_tol", 1e-6);
  options->SetIntegerValue("limited_memory_max_history", 30);
  options->SetIntegerValue("max_iter", o.max_iterations);
  options->SetNumericValue("max_cpu_time", o.max_solve_time);
  options->SetIntegerValue("print_level", o.print_level);
  options->SetStringValue("sb", "yes");  // no banner
  options->SetStringValue("nlp_scaling_method", "user-scaling");  // the NLP's own (see get_scaling_parameters)
  if (o.derivative_test) {
    options->SetStringValue("derivative_test", "first-order");
    options->SetNumericValue("derivative_test_perturbation", 1e-7);
    options->SetNumericValue("derivative_test_tol", 1e-4);
    options->SetNumericValue("point_perturbation_radius", 0.0);  // at the start itself: durations stay positive
    options->SetStringValue("derivative_test_print_all", "no");
  }
  if (!o.output_file.empty()) {
    options->SetStringValue("output_file", o.output_file);
    options->SetIntegerValue("file_print_level", std::max(o.print_level, 5));
  }
  // An empty options stream: a stray ./ipopt.opt in the user's directory must not change plans.
  std::istringstream no_options_file;
  if (app->Initialize(no_options_file) != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialize");
  return app;
}

// The last resort when refinement leaves a violation between collocation points: slowing the
// whole trajectory down uniformly (the minimum-snap shape is time-scaled exactly) brings the
// thrust, tilt and torques toward hover, up to 20 %.
void stretch_until_clean(const detail::ProgramData& d, const std::vector<double>& knot_payloads,
                         const Eigen::VectorXd& solution, const OptimizerOptions& options, OptimizationResult& result) {
  const int N = d.segments.segments();
  // Time scaling leaves the path as it is: joint angles and the base position cannot improve.
  for (const BoundViolation& v : result.violations)
    switch (v.id.kind) {
      case LimitKind::JointMin:
      case LimitKind::JointMax:
      case LimitKind::PositionMin:
      case LimitKind::PositionMax: return;
      default: break;
    }
  for (double factor = 1.005; factor <= 1.2 + 1e-12; factor *= 1.005) {
    Eigen::VectorXd p = solution;
    p.head(N) = (factor * solution.head(N)).cwiseMin(options.max_segment_time);
    if (!hold_vias(d, p)) return;
    const Eigen::VectorXd T = p.head(N);
    const detail::KnotDerivativeSolution solution_at = solve_at(d, p);
    if (!solution_at.ok) return;
    const detail::KnotDerivativeSolution& solution_x = solution_at;
    const FineCheck check = fine_check(d, solution_x.x, options.check_dt, options.threads);
    if (!check.violations.empty()) continue;
    result.trajectory = d.segments.trajectory(solution_x.x.data(), knot_payloads);
    result.knot_times = result.trajectory->com().knots();
    result.duration = result.trajectory->end_time();
    result.violations.clear();
    result.tightest = check.tightest;
    result.stretch = factor;
    result.cost = solution_x.cost + d.time_weight * T.sum();
    result.converged = true;
    return;
  }
}

// One solve of the program, by the options' solver: its solution, multipliers and status.
struct SolveOutcome {
  std::string solver;  // sqp | ipopt
  std::string status;
  bool solved = false;  // solved, or stopped stalled at its best feasible iterate
  Eigen::VectorXd solution;
  detail::ProgramMultipliers multipliers;
  double objective = 0.0;
  int iterations = 0;
  bool has_solution() const { return solution.size() > 0; }
};

// Ipopt's application, made when a solve first needs it (most plans never do: 0.3 ms of its
// options and initialization on forest_k0's 17 ms optimization).
class LazyIpopt {
 public:
  explicit LazyIpopt(const OptimizerOptions& options) : options_(options) {}
  Ipopt::IpoptApplication& get() {
    if (!IsValid(app_)) app_ = make_application(options_);
    return *app_;
  }

 private:
  const OptimizerOptions& options_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

SolveOutcome solve_with_ipopt(detail::TrajectoryProgram& program, const OptimizerOptions& options,
                              LazyIpopt& ipopt, const detail::ProgramMultipliers* warm) {
  Ipopt::IpoptApplication& app = ipopt.get();
  if (warm) set_warm_start(app);
  Ipopt::SmartPtr<detail::IpoptProgram> nlp = new detail::IpoptProgram(program, options.hessian == "bfgs", warm);
  const Ipopt::ApplicationReturnStatus status = app.OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  SolveOutcome out;
  out.solver = "ipopt";
  out.status = nlp->stalled() ? "Stalled_Feasible" : status_name(status);
  out.solved = solved(status) || nlp->stalled();
  out.iterations = nlp->iterations();
  if (nlp->has_solution()) {
    out.solution = nlp->solution();
    out.multipliers = nlp->multipliers();
    out.objective = nlp->objective();
  }
  return out;
}

SolveOutcome solve_with_sqp(detail::TrajectoryProgram& program, const OptimizerOptions& options,
                            detail::SqpResult* last, std::function<bool(const Eigen::VectorXd&)> update_rows) {
  detail::SqpOptions sqp;
  sqp.update_rows = std::move(update_rows);
  if (last) {
    sqp.hessian = last->hessian;
    sqp.penalty = last->penalty;
  }
  sqp.max_iterations = std::min(options.max_iterations, 300);
  sqp.tolerance = options.tolerance;
  sqp.max_time = options.max_solve_time;
  sqp.structured = options.structured_hessian;
  detail::SqpResult r = detail::solve_sqp(program, sqp);
  SolveOutcome out;
  out.solver = "sqp";
  out.status = detail::to_string(r.status);
  out.solved = r.status == detail::SqpResult::Status::Solved || r.status == detail::SqpResult::Status::Stalled;
  out.iterations = r.iterations;
  if (r.solution.size() > 0) {
    out.solution = r.solution;
    out.multipliers = r.multipliers;
    out.objective = r.objective;
  }
  if (last) *last = std::move(r);
  return out;
}

// sqp_state: the SQP's Hessian and penalty, carried from one solve of the same variables to
// the next; update_rows: the SQP's (SqpOptions), empty for fixed rows.
SolveOutcome solve_program(detail::TrajectoryProgram& program, const OptimizerOptions& options,
                           LazyIpopt& app, const detail::ProgramMultipliers* warm,
                           detail::SqpResult& sqp_state, std::function<bool(const Eigen::VectorXd&)> update_rows) {
  if (options.solver == "ipopt" || options.derivative_test || !options.output_file.empty())
    return solve_with_ipopt(program, options, app, warm);
  SolveOutcome sqp = solve_with_sqp(program, options, &sqp_state, std::move(update_rows));
  if (sqp.solved || options.solver == "sqp") return sqp;
  SolveOutcome ipopt = solve_with_ipopt(program, options, app, warm);
  ipopt.iterations += sqp.iterations;
  ipopt.status += " (after " + sqp.status + ")";
  return ipopt;
}

}  // namespace

std::vector<double> initial_durations(const Scene& scene, const std::vector<TrajectoryKnot>& knots,
                                      const OptimizerOptions& options) {
  validate(scene, knots, options);
  Model model = make_model(scene);
  const auto [rate, acceleration] = unit_move_peaks();
  const ActuatorLimits& limits = scene.robot.limits;
  std::vector<double> durations;
  for (std::size_t s = 0; s + 1 < knots.size(); ++s) {
    set_payload_mass(model, knots[s].payload);
    const double m = model.total_mass(), g = model.gravity;
    const double a_max = std::max(0.05 * g, std::min((limits.thrust_max / m - g) / 3.0, g * std::tan(limits.tilt_max) / 2.0));
    const Eigen::Vector3d c0 = hover_com(model, knots[s], knots[s].payload);
    const Eigen::Vector3d c1 = hover_com(model, knots[s + 1], knots[s].payload);
    double T = std::max(options.min_segment_time, std::sqrt(acceleration * (c1 - c0).norm() / a_max));
    T = std::max(T, rate * std::abs(knots[s + 1].yaw - knots[s].yaw) / 1.0);
    for (int j = 0; j < model.dof(); ++j)
      T = std::max(T, rate * std::abs(knots[s + 1].q[j] - knots[s].q[j]) / (0.5 * model.joints[j].limits.dq_max));
    durations.push_back(std::min(T, options.max_segment_time));
  }
  return durations;
}

OptimizationResult optimize_trajectory(const Scene& scene, const std::vector<TrajectoryKnot>& knots,
                                       const OptimizerOptions& options, const std::vector<double>& start_durations,
                                       const std::vector<std::pair<int, double>>& extra_points,
                                       const SolverWarmStart* warm_start, CollisionChecker* checker,
                                       const std::vector<std::pair<int, double>>& clearance_points) {
  validate(scene, knots, options);
  Problem problem = build_problem(scene, knots, options, checker);
  detail::ProgramData& d = problem.data;
  if (d.checker)
    for (const auto& [segment, u] : clearance_points)
      if (segment >= 0 && segment < d.segments.segments() && u >= 0.0 && u <= 1.0) d.clearance_points.push_back({segment, u});
  for (const auto& [segment, u] : extra_points)
    if (segment >= 0 && segment < d.segments.segments() && u >= 0.0 && u <= 1.0) d.points.push_back({segment, u});
  const std::vector<double> durations = start_durations.empty() ? initial_durations(scene, knots, options) : start_durations;
  if (static_cast<int>(durations.size()) != d.segments.segments())
    throw std::invalid_argument("the start needs one duration per segment");
  d.T_start = Eigen::Map<const Eigen::VectorXd>(durations.data(), durations.size())
                  .cwiseMax(options.min_segment_time)
                  .cwiseMin(options.max_segment_time);

  OptimizationResult result;
  const auto start = std::chrono::steady_clock::now();
  d.threads = options.threads;
  if (d.checker)
    for (int w = 1; w < thread_count(options.threads, std::numeric_limits<std::size_t>::max()); ++w)
      d.checker_copies.push_back(std::make_shared<CollisionChecker>(*d.checker));
  const double pick_radius = scene.world.clearance + options.clearance_horizon;
  const double skin = std::max(0.0, options.clearance_horizon - options.clearance_margin);  // update_pairs'
  if (d.checker) {
    // The start trajectory places the clearance points and picks their pairs.
    Eigen::VectorXd p0(d.segments.segments() + static_cast<Eigen::Index>(d.values.size()));
    p0 << d.T_start, d.values_start;
    const detail::KnotDerivativeSolution start_solution = solve_at(d, p0);
    place_clearance_points(d, start_solution, robot_reach(scene, d.checker->model()), options.clearance_spacing);
    result.overlapping_pairs = select_point_pairs(d, start_solution, pick_radius);
  }
  LazyIpopt app(options);
  // Each re-solve (points appended here, or knots refined by the caller) starts from the
  // last solve's multipliers.
  if (warm_start) result.last_solve = *warm_start;
  detail::SqpResult sqp_state;
  sqp_state.hessian = result.last_solve.sqp_hessian;
  sqp_state.penalty = result.last_solve.sqp_penalty;
  for (int round = 0; round <= options.max_refinements; ++round) {
    detail::ProgramMultipliers start_multipliers;
    const bool warm = matched_multipliers(d, result.last_solve, start_multipliers);
    detail::TrajectoryProgram program(d);
    std::function<bool(const Eigen::VectorXd&)> update_rows;
    if (d.checker && options.update_pairs)
      update_rows = [&](const Eigen::VectorXd& p) {
        if (program.point() != p && !(program.set_point(p.data()) && program.evaluate_rows())) return false;
        std::vector<std::size_t> changed = update_pairs(d, program.clearance_poses(), pick_radius, skin, result.overlapping_pairs);
        if (changed.empty()) return false;
        program.rows_changed(std::move(changed));
        return true;
      };
    const SolveOutcome outcome =
        solve_program(program, options, app, warm ? &start_multipliers : nullptr, sqp_state, std::move(update_rows));
    result.solves += 1;
    result.iterations += outcome.iterations;
    if (outcome.has_solution()) {
      result.last_solve.points.clear();
      for (const detail::CollocationPoint& p : d.points) result.last_solve.points.emplace_back(p.segment, p.u);
      result.last_solve.row_multipliers = outcome.multipliers.lambda;
      result.last_solve.sqp_hessian = sqp_state.hessian;
      result.last_solve.sqp_penalty = sqp_state.penalty;
    }
    result.solver = outcome.solver;
    result.status = outcome.status;
    result.collocation_points = static_cast<int>(d.points.size());
    if (!outcome.has_solution() || !outcome.solution.allFinite()) break;
    Eigen::VectorXd parameters = outcome.solution;
    const bool vias_held = hold_vias(d, parameters);
    const detail::KnotDerivativeSolution solution = solve_at(d, parameters);
    if (!solution.ok) break;
    const Eigen::VectorXd& x = solution.x;
    result.cost = outcome.objective;
    result.trajectory = d.segments.trajectory(x.data(), problem.knot_payloads);
    result.knot_times = result.trajectory->com().knots();
    result.duration = result.trajectory->end_time();
    const FineCheck check = fine_check(d, x, options.check_dt, options.threads);
    result.violations = check.violations;
    result.tightest = check.tightest;
    if (!vias_held) {
      result.status = "the via points' base origins could not be held (" + result.status + ")";
      break;
    }
    if (!outcome.solved) break;
    if (check.violations.empty()) {
      result.converged = true;
      break;
    }
    if (round == options.max_refinements) {
      stretch_until_clean(d, problem.knot_payloads, parameters, options, result);
      break;
    }
    // Refine where the continuous trajectory leaves a bound, from the current solution.
    d.points.insert(d.points.end(), check.worst_points.begin(), check.worst_points.end());
    for (const detail::CollocationPoint& p : check.worst_points) result.added_points.emplace_back(p.segment, p.u);
    d.T_start = parameters.head(d.segments.segments());
    d.values_start = parameters.tail(static_cast<Eigen::Index>(d.values.size()));
  }
  result.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.knots = knots;
  if (result.trajectory) {
    // The moved knots where the trajectory passes them (the knot times are the segments' starts).
    Model model = make_model(scene);
    for (std::size_t i = 0; i < knots.size(); ++i) {
      if (!free_knot(knots, i, options)) continue;
      const double t = result.knot_times[i];
      set_payload_mass(model, knots[i].payload);
      const FlatOutputs sigma = result.trajectory->at(t);
      const FlatnessMap map = flatness_map(model, sigma);
      TrajectoryKnot& knot = result.knots[i];
      knot.yaw = sigma.yaw[0];
      knot.q = sigma.eta[0];
      if (map.singularity == Singularity::None) knot.p_WB = map.p_WB;
    }
    // The separations the clearance rows hold (a solve's last point).
    if (d.checker) result.clearance_rows = detail::TrajectoryProgram(d).clearance_rows_count();
  }
  return result;
}

}  // namespace amflat
