#include "amflat/plan/plan.hpp"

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
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string format(double value, int digits = 4) {
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

// Two numbers compared in a message, with enough digits (from 4) that unequal ones read
// unequal: "needs 1.4222 N m, beyond 1.4219", never "1.422, beyond 1.422".
std::pair<std::string, std::string> format_apart(double a, double b) {
  for (int digits = 4; digits < 17; ++digits)
    if (a == b || format(a, digits) != format(b, digits)) return {format(a, digits), format(b, digits)};
  return {format(a, 17), format(b, 17)};
}

// The task point ending leg `leg` (via point or goal).
const TaskPoint& leg_end(const Scene& scene, int leg) {
  return leg < static_cast<int>(scene.task.via.size()) ? scene.task.via[leg] : scene.task.goal;
}

bool same_configuration(const TrajectoryKnot& a, const TrajectoryKnot& b) {
  return (a.p_WB - b.p_WB).norm() < 1e-9 && std::abs(a.yaw - b.yaw) < 1e-9 && (a.q - b.q).norm() < 1e-9;
}

}  // namespace

// Below the reserved bounds no trajectory exists: the optimizer plans within them.
std::vector<std::string> hover_failures(const Scene& scene, const LimitReserves& reserves, HoverPoints which) {
  Model model = make_model(scene);
  const LimitSet limits(scene, reserves);
  std::vector<std::string> failures;
  auto check = [&](const TaskPoint& point, const std::string& name, double payload) {
    set_payload_mass(model, payload);
    const LimitSample sample = hover_sample(static_hover_input(model, point.q), point.xyz_W, point.q);
    Eigen::VectorXd values;
    limits.evaluate(sample, true, values);
    for (int i : limits.violated(values, true)) {
      const Limit& l = limits.limits()[static_cast<std::size_t>(i)];
      const double value = values[i], bound = limits.signed_bound(i, value, true);
      const char* relation = l.side == BoundSide::Lower ? ", below " : l.side == BoundSide::Upper ? ", above " : ", beyond ";
      const auto [value_text, bound_text] = format_apart(value, bound);
      std::string text = l.name + ": hovering at " + name + " (payload " + format(payload) + " kg) needs " +
                         value_text + " " + l.unit + relation + bound_text + " " + l.unit;
      if (l.bound != l.limit)
        text += " (the limit " + format(limits.signed_bound(i, value, false)) + " " + l.unit +
                (l.side == BoundSide::Lower ? " raised by the " : " less the ") + reserve_name(l.reserve) + " reserve of " +
                format(100.0 * reserve_fraction(reserves, l.reserve)) +
                " %, " + reserve_option(l.reserve) + ")";
      failures.push_back(text);
    }
  };
  double payload = scene.task.payload;
  check(scene.task.start, "task.start", payload);
  for (std::size_t v = 0; v < scene.task.via.size(); ++v) {
    const TaskPoint& via = scene.task.via[v];
    const std::string name = "task.via[" + std::to_string(v) + "]";
    const bool change = via.payload && *via.payload != payload, stop = via.stops(payload);
    if (change) check(via, name, payload);  // arriving with the old payload
    if (change) payload = *via.payload;
    if (stop || which == HoverPoints::EveryTaskPoint) check(via, name, payload);
  }
  check(scene.task.goal, "task.goal", payload);
  return failures;
}

namespace {

RobotConfiguration configuration(const FlatnessMap& map) {
  return {map.p_WB, map.R_WB, map.q};
}

// The dynamic motion against the obstacles and itself at dt.
CollisionRound check_motion(const Scene& scene, CollisionChecker& checker, const PolynomialFlatTrajectory& trajectory,
                            double dt) {
  Model model = make_model(scene);
  CollisionRound round;
  round.min_clearance = std::numeric_limits<double>::infinity();
  const double clearance = scene.world.clearance;
  const std::vector<double>& knots = trajectory.com().knots();
  const std::vector<double>& durations = trajectory.com().durations();
  std::map<int, std::pair<double, double>> too_close;  // segment -> (smallest distance, its u)
  const int steps = std::max(1, static_cast<int>(std::ceil(trajectory.end_time() / dt)));
  for (int i = 0; i <= steps; ++i) {
    const double t = std::min(trajectory.end_time(), i * dt);
    set_payload_mass(model, trajectory.payload_at(t));
    const FlatnessMap map = flatness_motion(model, trajectory.at(t));
    if (map.singularity != Singularity::None) continue;  // the audit names it
    const RobotConfiguration x = configuration(map);
    // Overlaps (the checker's -1 markers) count as distance 0: no penetration depth is computed.
    const double obstacle = checker.obstacle_count() > 0 ? std::max(0.0, checker.obstacle_separation(x))
                                                         : std::numeric_limits<double>::infinity();
    const double self = checker.self_separation(x);
    const double distance = std::min(obstacle, self < 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
    if (distance < round.min_clearance) {
      round.min_clearance = distance;
      round.time = t;
      if (self < 0.0) round.closest = "a self-collision of the robot";
      else if (obstacle > 0.0) round.closest = describe(checker.closest_obstacle(x), scene);
      else round.closest = describe(checker.first_contact(x), scene) + " in contact";
    }
    if (distance < clearance) {
      const int segment = trajectory.com().segment_at(t);
      // A sample on a knot belongs to both segments that meet there.
      for (int s : {segment, std::abs(t - knots[segment]) < 1e-12 && segment > 0 ? segment - 1 : segment}) {
        const double u = std::clamp((t - knots[s]) / durations[s], 0.0, 1.0);
        auto [it, inserted] = too_close.try_emplace(s, distance, u);
        if (!inserted && distance < it->second.first) it->second = {distance, u};
      }
    }
  }
  for (const auto& [segment, closest] : too_close) {
    round.segments.push_back(segment);
    round.closest_u.push_back(closest.second);
  }
  return round;
}

// A knot on the planner's motion (collision-free at hover) in each given segment, where the
// dynamic motion came closest (at that fraction of the segment's time and of its straight
// hover motion, kept within its middle 60 %); the neighbours made exact, durations split.
// The fine check's collocation points follow their segments.
void refine(std::vector<TrajectoryKnot>& knots, std::vector<double>& durations, const std::vector<int>& segments,
            const std::vector<double>& closest_u, std::vector<std::pair<int, double>>& points) {
  for (std::size_t i = segments.size(); i-- > 0;) {
    const int s = segments[i];
    const double split = std::clamp(closest_u[i], 0.2, 0.8);
    for (auto& [segment, u] : points) {
      if (segment > s) segment += 1;
      else if (segment == s && u >= split) segment += 1, u = (u - split) / (1.0 - split);
      else if (segment == s) u = u / split;
    }
    const TrajectoryKnot &a = knots[s], &b = knots[s + 1];
    TrajectoryKnot knot;
    knot.p_WB = (1.0 - split) * a.p_WB + split * b.p_WB;
    knot.yaw = (1.0 - split) * a.yaw + split * b.yaw;
    knot.q = (1.0 - split) * a.q + split * b.q;
    knot.payload = a.payload;
    knot.leg = a.leg;
    knot.exact = true;
    knots[s].exact = knots[s + 1].exact = true;
    knots.insert(knots.begin() + s + 1, knot);
    const double T = durations[s];
    durations[s] = split * T;
    durations.insert(durations.begin() + s + 1, (1.0 - split) * T);
  }
}

// The straight hover motion between two knots keeps `clearance`, checked so that no robot
// point moves more than `step` between checks.
bool motion_clear(CollisionChecker& checker, const TrajectoryKnot& a, const TrajectoryKnot& b, double clearance,
                  double reach, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil(knot_motion(a, b, reach) / step)));
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const RobotConfiguration x = hover_configuration((1 - s) * a.p_WB + s * b.p_WB, (1 - s) * a.yaw + s * b.yaw,
                                                     (1 - s) * a.q + s * b.q);
    if (!checker.clear_by(x, clearance)) return false;
  }
  return true;
}

std::string describe_violation(const BoundViolation& v) {
  if (v.constraint == "singularity")
    return "the trajectory reaches a singularity of the flatness map (free fall or a tilt of pi/2) at t = " +
           format(v.time) + " s";
  const auto [value, bound] = format_apart(v.value, v.bound);
  return v.constraint + ": reaches " + value + " at t = " + format(v.time) + " s, beyond its bound " + bound +
         " (with the reserve)";
}

// Where time t lies in the plan, for messages: "at task.goal" at a task point, else "on leg 2
// (task.via[0] to task.goal)"; "" without knots.
std::string place_in_plan(const Scene& scene, const std::vector<TrajectoryKnot>& knots, const std::vector<double>& times,
                          double t) {
  if (knots.size() < 2 || times.size() != knots.size()) return "";
  const int legs = static_cast<int>(scene.task.via.size()) + 1;
  auto task_point = [&](int boundary) {
    return boundary <= 0 ? std::string("task.start")
                         : boundary >= legs ? std::string("task.goal") : "task.via[" + std::to_string(boundary - 1) + "]";
  };
  for (std::size_t i = 0; i < knots.size(); ++i)
    if (knots[i].exact && std::abs(t - times[i]) <= 1e-6 * std::max(1.0, std::abs(t)))
      return "at " + task_point(i + 1 == knots.size() ? legs : knots[i].leg);
  const auto after = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t segment =
      std::min<std::size_t>(after == times.begin() ? 0 : static_cast<std::size_t>(after - times.begin()) - 1, knots.size() - 2);
  const int leg = knots[segment].leg;
  return "on leg " + std::to_string(leg + 1) + " (" + task_point(leg) + " to " + task_point(leg + 1) + ")";
}

}  // namespace

std::vector<TrajectoryKnot> straighten_yaw(const Scene& scene, const std::vector<TrajectoryKnot>& knots, double clearance) {
  CollisionChecker checker(scene);
  return straighten_yaw(scene, checker, knots, clearance);
}

std::vector<TrajectoryKnot> straighten_yaw(const Scene& scene, CollisionChecker& checker,
                                           const std::vector<TrajectoryKnot>& knots, double clearance) {
  const double reach = robot_reach(scene, make_model(scene));
  // Where along the leg's path the turn happens: spread over all of it first; then in its
  // first or second half (or quarter), for legs where the turn has to be done before or
  // after a narrow part (a box-shaped base lining up with a gap).
  const std::array<std::pair<double, double>, 5> turn_spans = {{{0.0, 1.0}, {0.0, 0.5}, {0.5, 1.0}, {0.0, 0.25}, {0.75, 1.0}}};
  std::vector<TrajectoryKnot> out = knots;
  double shift = 0.0;  // 2 pi multiples taken off the task points so far
  std::size_t a = 0;
  while (a + 1 < out.size()) {
    std::size_t b = a + 1;
    while (b + 1 < out.size() && !out[b].exact) ++b;
    for (std::size_t i = a + 1; i <= b; ++i) out[i].yaw -= shift;
    // The short way from the leg's start to its end, along the base's path.
    const double end_yaw = out[a].yaw + std::remainder(out[b].yaw - out[a].yaw, 2.0 * M_PI);
    std::vector<double> along = {0.0};
    for (std::size_t i = a + 1; i <= b; ++i) along.push_back(along.back() + (out[i].p_WB - out[i - 1].p_WB).norm());
    for (const auto& [s0, s1] : turn_spans) {
      std::vector<TrajectoryKnot> leg(out.begin() + a, out.begin() + b + 1);
      for (std::size_t i = 1; i < leg.size(); ++i) {
        const double s = along.back() > 0.0 ? along[i] / along.back() : static_cast<double>(i) / (leg.size() - 1);
        leg[i].yaw = out[a].yaw + std::clamp((s - s0) / (s1 - s0), 0.0, 1.0) * (end_yaw - out[a].yaw);
      }
      bool clear = true;
      for (std::size_t i = 0; clear && i + 1 < leg.size(); ++i)
        clear = motion_clear(checker, leg[i], leg[i + 1], clearance, reach, 0.01);
      if (clear) {
        shift += out[b].yaw - end_yaw;
        std::copy(leg.begin(), leg.end(), out.begin() + a);
        break;
      }
    }
    a = b;
  }
  return out;
}

std::vector<TrajectoryKnot> sparse_knots(const Scene& scene, const std::vector<TrajectoryKnot>& knots, double clearance) {
  CollisionChecker checker(scene);
  return sparse_knots(scene, checker, knots, clearance);
}

std::vector<TrajectoryKnot> sparse_knots(const Scene& scene, CollisionChecker& checker,
                                         const std::vector<TrajectoryKnot>& knots, double clearance) {
  const double reach = robot_reach(scene, make_model(scene));
  std::vector<TrajectoryKnot> kept = {knots.front()};
  std::size_t i = 0;
  while (i + 1 < knots.size()) {
    // The next task point bounds the look-ahead: task points stay.
    std::size_t last = i + 1;
    while (last + 1 < knots.size() && !knots[last].exact) ++last;
    std::size_t j = last;
    while (j > i + 1 && !motion_clear(checker, knots[i], knots[j], clearance, reach, 0.01)) --j;
    kept.push_back(knots[j]);
    i = j;
  }
  return kept;
}

std::vector<TrajectoryKnot> knots_from_waypoints(const Scene& scene, const WaypointPlan& plan) {
  std::vector<TrajectoryKnot> knots;
  double payload = scene.task.payload;
  for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
    const Waypoint& w = plan.waypoints[i];
    TrajectoryKnot knot;
    knot.p_WB = w.p_WB;
    knot.yaw = w.yaw;
    knot.q = w.q;
    const bool last_of_leg = i + 1 == plan.waypoints.size() || plan.waypoints[i + 1].leg != w.leg;
    // A knot starts the segment after it: a leg's end starts the next leg.
    knot.leg = last_of_leg && i + 1 < plan.waypoints.size() ? w.leg + 1 : w.leg;
    knot.exact = i == 0 || last_of_leg;
    knot.rest = i == 0 || i + 1 == plan.waypoints.size();
    if (last_of_leg) {
      const TaskPoint& end = leg_end(scene, w.leg);
      knot.rest = knot.rest || end.stops(payload);
      payload = end.payload.value_or(payload);
    }
    knot.payload = payload;
    if (!knots.empty() && same_configuration(knots.back(), knot) && knots.back().payload == knot.payload) {
      // A repeated configuration (a via point at the previous point): one knot with both roles.
      // With a payload change the two stay: a hover segment between them holds each payload.
      TrajectoryKnot& previous = knots.back();
      previous.rest = previous.rest || knot.rest;
      previous.exact = true;
      continue;
    }
    if (!knots.empty() && same_configuration(knots.back(), knot)) knots.back().rest = knot.rest = true;
    knots.push_back(knot);
  }
  // A hover after a payload change at the goal (the last segment carries the final payload),
  // and for a goal at the start.
  if (knots.size() == 1 || knots.back().payload != knots[knots.size() - 2].payload) {
    knots.push_back(knots.back());
    knots[knots.size() - 2].rest = true;
  }
  return knots;
}

std::vector<TrajectorySample> sample_trajectory(const Scene& scene, const FlatTrajectory& trajectory, double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("the sampling interval must be positive");
  Model model = make_model(scene);
  const double t0 = trajectory.start_time(), t1 = trajectory.end_time();
  // Uniform intervals that end at the end (the trajectory file's grid, which the optimizer's
  // fine check samples too).
  const long steps = uniform_steps(t1 - t0, dt);
  const double step = (t1 - t0) / static_cast<double>(steps);
  std::vector<TrajectorySample> samples;
  samples.reserve(steps + 1);
  for (long i = 0; i <= steps; ++i) {
    const double t = i == steps ? t1 : t0 + static_cast<double>(i) * step;
    const double payload = trajectory.payload_at(t);
    set_payload_mass(model, payload);
    const FlatnessMap map = flatness_map(model, trajectory.at(t));
    if (map.singularity != Singularity::None)
      throw std::runtime_error("the trajectory is singular (" + std::string(to_string(map.singularity)) + ") at t = " +
                               format(t) + " s");
    samples.push_back(to_trajectory_sample(map, t, payload));
  }
  if (!scene.robot.rotors.empty()) fill_rotor_thrusts(LimitSet(scene), samples);
  return samples;
}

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

PlanResult plan_once(const Scene& scene, const PlanOptions& options) {
  const Clock::time_point start = Clock::now();
  auto starting = [&](const char* name) {
    if (options.progress) options.progress(name);
  };
  PlanResult result;
  auto finish = [&](const std::string& stage, const std::string& failure) {
    result.stage = stage;
    result.failure = failure;
    result.feasible = failure.empty();
    result.times.total = seconds_since(start);
    return result;
  };

  validate_optimizer_options(options.optimizer);  // bad options fail before any planning
  if (const std::vector<std::string> failures = hover_failures(scene, options.optimizer.reserves); !failures.empty())
    return finish("hover", failures.front());
  result.hover_checked = true;
  starting("waypoints");
  const Clock::time_point waypoints_start = Clock::now();
  result.waypoints = plan_waypoints(scene, waypoint_options(scene, options));
  result.times.waypoints = seconds_since(waypoints_start);
  if (!result.waypoints.solved) return finish("waypoints", result.waypoints.failure);

  // The collision world (meshes included) built once for the stages after the waypoints.
  CollisionChecker checker(scene);
  const double clearance = result.waypoints.required_clearance;
  result.knots = sparse_knots(scene, checker,
                              straighten_yaw(scene, checker, knots_from_waypoints(scene, result.waypoints), clearance),
                              clearance);

  starting("optimization");
  const Clock::time_point optimization_start = Clock::now();
  OptimizerOptions optimizer = options.optimizer;
  if (options.motion_clearance) optimizer.shape_path = true;
  CollisionChecker* rows = options.motion_clearance ? &checker : nullptr;
  std::vector<double> durations = initial_durations(scene, result.knots, optimizer);
  result.optimization = optimize_trajectory(scene, result.knots, optimizer, durations, {}, nullptr, rows);
  result.optimization_iterations = result.optimization.iterations;
  result.times.optimization = seconds_since(optimization_start);

  starting("refinement");
  const Clock::time_point refinement_start = Clock::now();
  std::vector<std::pair<int, double>> points = result.optimization.added_points;
  std::vector<std::pair<int, double>> clearance_points;  // added where the motion came too close
  for (int round = 0; result.optimization.converged; ++round) {
    CollisionRound check = check_motion(scene, checker, *result.optimization.trajectory, options.collision_dt);
    if (check.segments.empty() || round == options.max_collision_rounds) {
      result.collision_rounds.push_back(check);
      break;
    }
    // With clearance rows, the first half of the rounds add clearance points where the motion
    // came too close, on the same knots; then (and without rows) a knot goes there.
    const bool add_points = rows && round < options.max_collision_rounds / 2;
    check.knots_added = add_points ? 0 : static_cast<int>(check.segments.size());
    result.collision_rounds.push_back(check);
    durations = result.optimization.trajectory->com().durations();
    result.knots = result.optimization.knots;  // where the free knots moved to
    SolverWarmStart warm = result.optimization.last_solve;
    if (add_points) {
      for (std::size_t i = 0; i < check.segments.size(); ++i) clearance_points.emplace_back(check.segments[i], check.closest_u[i]);
      result.optimization =
          optimize_trajectory(scene, result.knots, optimizer, durations, points, &warm, rows, clearance_points);
    } else {
      // The last solve's points move with their segments too: the re-solve starts from their
      // multipliers where its points are the same.
      const std::size_t carried = points.size();
      points.insert(points.end(), warm.points.begin(), warm.points.end());
      refine(result.knots, durations, check.segments, check.closest_u, points);
      warm.points.assign(points.begin() + static_cast<std::ptrdiff_t>(carried), points.end());
      points.resize(carried);
      clearance_points.clear();  // the segments changed
      result.optimization = optimize_trajectory(scene, result.knots, optimizer, durations, points, &warm, rows);
    }
    points.insert(points.end(), result.optimization.added_points.begin(), result.optimization.added_points.end());
    result.optimization_iterations += result.optimization.iterations;
  }
  result.times.refinement = seconds_since(refinement_start);
  if (!result.optimization.knots.empty()) result.knots = result.optimization.knots;

  const OptimizationResult& opt = result.optimization;
  if (!opt.trajectory) return finish("optimization", "Ipopt found no trajectory (" + opt.status + ")");
  if (!opt.converged) {
    std::string failure = "Ipopt: " + opt.status;
    if (!opt.violations.empty()) {
      const auto worst = std::max_element(opt.violations.begin(), opt.violations.end(), [](const auto& a, const auto& b) {
        return a.slack > b.slack;
      });
      const std::string place = place_in_plan(scene, opt.knots, opt.knot_times, worst->time);
      failure = describe_violation(*worst) + (place.empty() ? "" : " " + place) + " (" + failure + ")";
    } else if (!opt.tightest.constraint.empty()) {
      // Stopped within every bound: the constraint with the least room is what held it.
      const BoundViolation& t = opt.tightest;
      const std::string place = place_in_plan(scene, opt.knots, opt.knot_times, t.time);
      failure += " at a trajectory within every bound; its tightest, " + t.constraint + ", reaches " + format(t.value) +
                 " at t = " + format(t.time) + " s" + (place.empty() ? "" : " " + place) + ", against its bound " +
                 format(t.bound) + " (with the reserve)";
    }
    // Slowing down is the optimizer's only freedom: say when it ran out of it.
    const std::vector<double>& T = opt.trajectory->com().durations();
    if (!T.empty() && *std::min_element(T.begin(), T.end()) >= options.optimizer.max_segment_time * (1.0 - 1e-6))
      failure += "; every segment is at its longest allowed duration (" + format(options.optimizer.max_segment_time) + " s)";
    return finish("optimization", failure);
  }

  starting("audit");
  const Clock::time_point audit_start = Clock::now();
  try {
    result.samples = sample_trajectory(scene, *opt.trajectory, options.audit_dt);
  } catch (const std::runtime_error& e) {  // a singular point of the flatness map
    return finish("audit", e.what());
  }
  AuditOptions audit_options;
  audit_options.clearance_stride = options.audit_clearance_stride;
  result.audit = audit_trajectory(scene, checker, result.samples, audit_options);
  result.times.audit = seconds_since(audit_start);

  if (options.track) {
    starting("tracking");
    const Clock::time_point tracking_start = Clock::now();
    try {
      result.tracking = simulate_closed_loop(make_model(scene), *opt.trajectory, options.controller, options.closed_loop);
    } catch (const std::invalid_argument& e) {  // e.g. too long to simulate (over 2e6 updates)
      return finish("tracking", e.what());
    }
    result.times.tracking = seconds_since(tracking_start);
    if (options.robustness.trials > 0 && result.tracking->summary.feasible) {
      starting("robustness");
      const Clock::time_point robustness_start = Clock::now();
      RobustnessOptions robustness = options.robustness;
      if (robustness.ranges.drag_area < 0.0) robustness.ranges.drag_area = base_drag_area(scene);
      result.robustness =
          run_robustness_trials(make_model(scene), *opt.trajectory, options.controller, options.closed_loop, robustness);
      result.times.robustness = seconds_since(robustness_start);
    }
  }

  const CollisionRound& last = result.collision_rounds.back();
  if (!last.segments.empty())
    return finish("collision", "the motion comes within " + format(last.min_clearance) + " m (clearance " +
                                   format(scene.world.clearance) + " m) at t = " + format(last.time) + " s: " +
                                   last.closest + ", after " + std::to_string(result.collision_rounds.size() - 1) +
                                   " refinement rounds");
  const TrajectoryAudit& audit = *result.audit;
  if (!audit.within_limits || !audit.collision_free || !audit.consistent)
    return finish("audit", audit.findings.empty() ? "the audit failed" : audit.findings.front());
  if (result.tracking && !result.tracking->summary.feasible)
    return finish("tracking", result.tracking->summary.findings.empty() ? "tracking failed"
                                                                        : result.tracking->summary.findings.front());
  if (result.robustness && result.robustness->status == "failed") return finish("robustness", result.robustness->verdict);
  return finish("", "");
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
  fallback.times.total += first.times.total;
  fallback.optimization_iterations += first.optimization_iterations;
  return fallback;
}

}  // namespace amflat
