#include "amflat/plan/plan.hpp"
#include "amflat/plan/planning_problem.hpp"
#include "plan_detail.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/limits/limit_set.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/rotation.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>


namespace amflat {

using namespace plan_detail;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

PlannerOptions waypoint_options(const Scene& scene, const PlanOptions& options) {
  PlannerOptions planner = options.planner;
  if (options.motion_clearance) planner.clearance_allowance = 0.0;
  if (!planner.holdable) {
    auto limits = std::make_shared<const LimitSet>(scene, options.optimizer.reserves);
    planner.holdable = [limits](const ControlInput& u, const Eigen::VectorXd& q) {
      LimitSample sample = hover_sample(u, Eigen::Vector3d::Zero(), q);
      Eigen::VectorXd values;
      limits->evaluate(sample, true, values);
      for (int i = 0; i < static_cast<int>(limits->limits().size()); ++i) {
        // Only the hover's inputs: the configuration's own bounds are the planner's state space.
        if (!is_input_limit(limits->limits()[static_cast<std::size_t>(i)].id.kind)) continue;
        if (limits->margin(i, values[i], true) < 0.0) return false;
      }
      return true;
    };
  }
  return planner;
}

namespace {

// Seconds spent in f, added to `slot`.
template <class F>
auto timed(double& slot, F&& f) {
  const Clock::time_point start = Clock::now();
  struct Add {
    double& slot;
    Clock::time_point start;
    ~Add() { slot += seconds_since(start); }
  } add{slot, start};
  return f();
}

// The knots the optimizer starts from: the waypoints, yaw turned the short way, thinned where
// the straight hover motion between knots stays clear.
std::vector<TrajectoryKnot> start_knots(PlanningProblem& problem, const WaypointPlan& waypoints) {
  const double clearance = waypoints.required_clearance;
  const std::vector<TrajectoryKnot> knots = knots_from_waypoints(problem.scene, waypoints);
  return sparse_knots(problem.scene, problem.world, straighten_yaw(problem.scene, problem.world, knots, clearance), clearance);
}

// Re-solves until the dynamic motion keeps its clearance (or the rounds run out): with
// clearance rows, the first half of the rounds add clearance points where the motion came too
// close, on the same knots; then (and without rows) a knot goes there.
void refine_until_clear(PlanningProblem& problem, const PlanOptions& options, const OptimizerOptions& optimizer,
                        CollisionChecker* rows, PlanResult& result) {
  std::vector<std::pair<int, double>> points = result.optimization.added_points;
  std::vector<std::pair<int, double>> clearance_points;  // added where the motion came too close
  for (int round = 0; result.optimization.converged; ++round) {
    CollisionRound check = check_motion(problem.scene, problem.world, *result.optimization.trajectory, options.collision_dt);
    if (check.segments.empty() || round == options.max_collision_rounds) {
      result.collision_rounds.push_back(check);
      break;
    }
    const bool add_points = rows && round < options.max_collision_rounds / 2;
    check.knots_added = add_points ? 0 : static_cast<int>(check.segments.size());
    result.collision_rounds.push_back(check);
    std::vector<double> durations = result.optimization.trajectory->com().durations();
    result.knots = result.optimization.knots;  // where the free knots moved to
    SolverWarmStart warm = result.optimization.last_solve;
    if (add_points) {
      for (std::size_t i = 0; i < check.segments.size(); ++i) clearance_points.emplace_back(check.segments[i], check.closest_u[i]);
      result.optimization =
          optimize_trajectory(problem.scene, result.knots, optimizer, durations, points, &warm, rows, clearance_points);
    } else {
      // The last solve's points move with their segments too: the re-solve starts from their
      // multipliers where its points are the same.
      const std::size_t carried = points.size();
      points.insert(points.end(), warm.points.begin(), warm.points.end());
      refine(result.knots, durations, check.segments, check.closest_u, points);
      warm.points.assign(points.begin() + static_cast<std::ptrdiff_t>(carried), points.end());
      points.resize(carried);
      clearance_points.clear();  // the segments changed
      result.optimization = optimize_trajectory(problem.scene, result.knots, optimizer, durations, points, &warm, rows);
    }
    points.insert(points.end(), result.optimization.added_points.begin(), result.optimization.added_points.end());
    result.optimization_iterations += result.optimization.iterations;
  }
  if (!result.optimization.knots.empty()) result.knots = result.optimization.knots;
}

// The optimization from result.knots, then its refinement (times added to result's).
void optimize_and_refine(PlanningProblem& problem, const PlanOptions& options, const OptimizerOptions& optimizer,
                         CollisionChecker* rows, const std::function<void(const char*)>& starting, PlanResult& result) {
  starting("optimization");
  const Scene& scene = problem.scene;
  result.optimization = timed(result.times.optimization, [&] {
    return optimize_trajectory(scene, result.knots, optimizer, initial_durations(scene, result.knots, optimizer), {},
                               nullptr, rows);
  });
  result.optimization_iterations = result.optimization.iterations;
  starting("refinement");
  timed(result.times.refinement, [&] { refine_until_clear(problem, options, optimizer, rows, result); });
}

// The trajectory file's samples and their audit; "" or why the samples could not be made.
std::string audit(PlanningProblem& problem, const PlanOptions& options, PlanResult& result) {
  try {
    result.samples = sample_trajectory(problem.scene, *result.optimization.trajectory, options.audit_dt, options.threads);
  } catch (const std::runtime_error& e) {  // a singular point of the flatness map
    return e.what();
  }
  AuditOptions audit_options;
  audit_options.clearance_stride = options.audit_clearance_stride;
  audit_options.threads = options.threads;
  result.audit = audit_trajectory(problem.scene, problem.world, result.samples, audit_options);
  return "";
}

// The nominal closed loop, then (when it is feasible) the disturbed trials; "" or why the
// loop could not be flown.
std::string fly(const PlanningProblem& problem, const PlanOptions& options,
                const std::function<void(const char*)>& starting, PlanResult& result) {
  const PolynomialFlatTrajectory& trajectory = *result.optimization.trajectory;
  starting("tracking");
  try {
    result.tracking = timed(result.times.tracking, [&] {
      return simulate_closed_loop(problem.model, trajectory, options.controller, options.closed_loop);
    });
  } catch (const std::invalid_argument& e) {  // e.g. too long to simulate (over 2e6 updates)
    return e.what();
  }
  if (options.robustness.trials == 0 || !result.tracking->summary.feasible) return "";
  starting("robustness");
  RobustnessOptions robustness = options.robustness;
  if (robustness.ranges.drag_area < 0.0) robustness.ranges.drag_area = base_drag_area(problem.scene);
  result.robustness = timed(result.times.robustness, [&] {
    return run_robustness_trials(problem.model, trajectory, options.controller, options.closed_loop, robustness);
  });
  return "";
}

// The first stage, in pipeline order, whose result says infeasible, and why.
std::pair<std::string, std::string> verdict(const Scene& scene, const PlanResult& result) {
  if (std::string failure = collision_failure(scene, result.collision_rounds); !failure.empty())
    return {"collision", failure};
  const TrajectoryAudit& audit = *result.audit;
  if (!audit.within_limits || !audit.collision_free || !audit.consistent)
    return {"audit", audit.findings.empty() ? "the audit failed" : audit.findings.front()};
  if (result.tracking && !result.tracking->summary.feasible)
    return {"tracking", result.tracking->summary.findings.empty() ? "tracking failed" : result.tracking->summary.findings.front()};
  if (result.robustness && result.robustness->status == "failed") return {"robustness", result.robustness->verdict};
  return {"", ""};
}

PlanResult plan_once(const Scene& scene, const PlanOptions& options) {
  const Clock::time_point start = Clock::now();
  const std::function<void(const char*)> starting = [&](const char* name) {
    if (options.progress) options.progress(name);
  };
  PlanResult result;
  auto finish = [&](const std::string& stage, const std::string& failure) {
    result.stage = stage;
    result.failure = failure;
    result.feasible = failure.empty();
    result.times.total = seconds_since(start);
    return std::move(result);  // a copy of the samples and rounds cost 4 % of a k = 0 plan
  };

  validate_optimizer_options(options.optimizer);  // bad options fail before any planning
  if (const std::vector<std::string> failures = hover_failures(scene, options.optimizer.reserves); !failures.empty())
    return finish("hover", failures.front());
  result.hover_checked = true;

  starting("waypoints");
  PlanningProblem problem(scene);
  result.waypoints = timed(result.times.waypoints,
                           [&] { return plan_waypoints(scene, problem.world, waypoint_options(scene, options)); });
  if (!result.waypoints.solved) return finish("waypoints", result.waypoints.failure);
  result.knots = start_knots(problem, result.waypoints);

  OptimizerOptions optimizer = options.optimizer;
  if (options.motion_clearance) optimizer.shape_path = true;
  optimizer.threads = options.threads;
  CollisionChecker* rows = options.motion_clearance ? &problem.world : nullptr;
  // The structured Hessian's attempt leaves Ipopt to the retry without it: a path it finds
  // that the SQP cannot finish is cheaper to plan again than to hand to Ipopt.
  const bool retry = optimizer.structured_hessian;
  OptimizerOptions attempt = optimizer;
  if (retry && attempt.solver == "auto") attempt.solver = "sqp";
  const std::vector<TrajectoryKnot> knots = result.knots;
  optimize_and_refine(problem, options, attempt, rows, starting, result);
  // A first solve that could not lower the rows' l1 violation from the start at all (the
  // start itself is the trouble, e.g. a loop out of the world's bounds through a via point
  // the path turns back at) is not helped by another Hessian or by Ipopt, which took its
  // whole time limit there (arm3_nonplanar, seed 3): the caller's fallback (the tilt
  // allowance, motion clearance only) takes it.
  const bool start_infeasible = options.motion_clearance && result.optimization.solves == 1 &&
                                result.collision_rounds.size() <= 1 &&
                                result.optimization.status.find("SQP_Locally_Infeasible") != std::string::npos;
  if (retry && !result.optimization.converged && !start_infeasible) {
    const int iterations = result.optimization_iterations;
    result.knots = knots;
    result.collision_rounds.clear();
    optimizer.structured_hessian = false;
    optimize_and_refine(problem, options, optimizer, rows, starting, result);
    result.optimization_iterations += iterations;
  }
  const OptimizationResult& opt = result.optimization;
  if (!opt.trajectory) return finish("optimization", "Ipopt found no trajectory (" + opt.status + ")");
  if (!opt.converged) return finish("optimization", optimization_failure(scene, opt, options.optimizer.max_segment_time));

  starting("audit");
  if (const std::string failure = timed(result.times.audit, [&] { return audit(problem, options, result); }); !failure.empty())
    return finish("audit", failure);
  if (options.track)
    if (const std::string failure = fly(problem, options, starting, result); !failure.empty()) return finish("tracking", failure);
  const auto [stage, failure] = verdict(scene, result);
  return finish(stage, failure);
}

}  // namespace

PlanResult plan_trajectory(const Scene& scene, const PlanOptions& options) {
  check_robustness_options(options.robustness);
  if (!options.motion_clearance) return plan_once(scene, options);
  // A failed motion-clearance solve gets the conservative mode's attempt: a plan that the
  // tilt allowance makes is never refused for the path shaping's sake. The first attempt's
  // solves are capped at 10 s of CPU each.
  PlanOptions first_options = options;
  first_options.optimizer.max_solve_time = std::min(options.optimizer.max_solve_time, kMotionClearanceSolveTime);
  PlanResult first = plan_once(scene, first_options);
  if (first.feasible || (first.stage != "optimization" && first.stage != "collision" && first.stage != "audit"))
    return first;
  PlanOptions fallback_options = options;
  fallback_options.motion_clearance = false;
  if (options.progress) options.progress("fallback");
  PlanResult fallback;
  try {
    fallback = plan_once(scene, fallback_options);
  } catch (const TaskPointError&) {  // a task point within the allowance: the first verdict stands
    return first;
  }
  if (!fallback.feasible) return first;
  fallback.fallback = "motion clearance: " + first.stage + ": " + first.failure +
                      "; planned with the tilt allowance instead (--tilt-allowance)";
  fallback.times.first_attempt = first.times.total;
  fallback.times.total += first.times.total;
  fallback.optimization_iterations += first.optimization_iterations;
  return fallback;
}

}  // namespace amflat
