#include "amflat/planning/waypoint_planner.hpp"

#include "configuration_space.hpp"
#include "passage_sampler.hpp"

#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <sstream>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace amflat {
namespace {

using planning::HoverValidity;

std::string format(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// OMPL's RNG hands each new generator a seed from one seeded sequence; re-seeding it before
// each plan makes runs repeatable (OMPL logs an error when seeds were drawn before: muted).
void seed_ompl(unsigned seed) {
  const ompl::msg::LogLevel level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(level);
}

struct TaskPointRef {
  std::string name;
  const TaskPoint* point;
};

std::vector<TaskPointRef> task_points(const Scene& scene) {
  // Named as the scene file's fields are.
  std::vector<TaskPointRef> points = {{"task.start", &scene.task.start}};
  for (std::size_t i = 0; i < scene.task.via.size(); ++i)
    points.push_back({"task.via[" + std::to_string(i) + "]", &scene.task.via[i]});
  points.push_back({"task.goal", &scene.task.goal});
  return points;
}

std::optional<TaskPointProblem> task_point_problem(CollisionChecker& checker, const Scene& scene,
                                                   const std::string& name, const TaskPoint& point, double clearance) {
  const RobotConfiguration x = hover_configuration(point.xyz_W, point.yaw, point.q);
  // Overlaps first, without penetration depths (EPA can abort inside Debian's libfcl).
  if (checker.self_separation(x) < 0.0)
    return TaskPointProblem{name, name + ": the arm collides with itself (" + describe(checker.closest_self(x), scene) + ")", -1};
  const ClosestPair contact = checker.first_contact(x);
  if (contact.found)
    return TaskPointProblem{name, name + ": " + describe(contact, scene) + " are in collision; the plan needs " +
                                      format(clearance) + " m of clearance",
                            contact.obstacle};
  const ClosestPair p = checker.closest_obstacle(x);
  if (p.found && p.distance < clearance)
    return TaskPointProblem{
        name,
        name + ": " + describe(p, scene) + " are " +
            (p.distance < 0.0 ? "in collision (" + format(-p.distance) + " m deep)" : format(p.distance) + " m apart") +
            "; the plan needs " + format(clearance) + " m" +
            (clearance > scene.world.clearance ? " (world.clearance " + format(scene.world.clearance) +
                                                     " + tilt allowance " + format(clearance - scene.world.clearance) + ")"
                                               : " (world.clearance)"),
        p.obstacle};
  return std::nullopt;
}

}  // namespace

std::vector<TaskPointProblem> task_point_problems(const Scene& scene, CollisionChecker& checker, double clearance) {
  std::vector<TaskPointProblem> problems;
  for (const TaskPointRef& ref : task_points(scene))
    if (auto problem = task_point_problem(checker, scene, ref.name, *ref.point, clearance)) problems.push_back(*problem);
  return problems;
}

double tilt_allowance(const Scene& scene) {
  const Shape& s = scene.robot.base.collision;
  const double r = s.type == Shape::Type::Box ? 0.5 * std::hypot(s.box_size.x(), s.box_size.y()) : s.radius;
  return r * std::sin(scene.robot.limits.tilt_max);
}

std::vector<std::string> planner_names() {
  return {"rrtconnect", "rrtstar", "informedrrtstar", "bitstar", "prmstar", "lbkpiece"};
}

WaypointPlan plan_waypoints(const Scene& scene, const PlannerOptions& options) {
  return plan_waypoints(scene, CollisionChecker(scene), options);
}

WaypointPlan plan_waypoints(const Scene& scene, const CollisionChecker& world, const PlannerOptions& options) {
  if (options.iterations < 1 || options.iterations > kMaxPlannerIterations)
    throw std::invalid_argument("the planner's iteration budget must be in [1, 1e8]");
  if (!(options.time_limit > 0.0) || !(options.time_limit <= kMaxPlannerTimeLimit))
    throw std::invalid_argument("the time limit must be in (0, 3600] s per leg");
  if (options.seed == 0) throw std::invalid_argument("the seed must be > 0");
  if (!(options.bridge_share >= 0.0 && options.bridge_share <= 0.9))
    throw std::invalid_argument("the bridge-test share of the samples must be in [0, 0.9]");
  if (!(options.resolution > 0.0)) throw std::invalid_argument("the check resolution must be > 0");
  if (!(options.yaw_weight > 0.0) || !(options.joint_weight > 0.0) || !std::isfinite(options.yaw_weight) ||
      !std::isfinite(options.joint_weight))
    throw std::invalid_argument("the yaw and joint distance weights must be finite and > 0");
  const int k = scene.robot.dof();
  WaypointPlan plan;
  const double allowance = options.clearance_allowance.value_or(tilt_allowance(scene));
  if (!(allowance >= 0.0) || !(allowance <= 10.0)) throw std::invalid_argument("the clearance allowance must be in [0, 10] m");
  plan.required_clearance = scene.world.clearance + allowance;
  {
    CollisionChecker checker(world);
    const std::vector<TaskPointProblem> problems = task_point_problems(scene, checker, plan.required_clearance);
    if (!problems.empty()) throw TaskPointError(problems.front().message);
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  seed_ompl(options.seed);

  const std::vector<TaskPointRef> points = task_points(scene);
  plan.min_clearance = std::numeric_limits<double>::infinity();
  double yaw_unwrapped = scene.task.start.yaw;
  double payload = scene.task.payload;  // carried on the leg
  for (std::size_t leg = 0; leg + 1 < points.size(); ++leg) {
    const auto start_time = std::chrono::steady_clock::now();
    if (leg > 0) payload = points[leg].point->payload.value_or(payload);
    auto space = planning::make_space(scene, options);
    og::SimpleSetup setup(space);
    const ob::SpaceInformationPtr si = setup.getSpaceInformation();
    auto validity =
        std::make_shared<HoverValidity>(si, world, plan.required_clearance, payload, options.holdable);
    if (!validity->holdable(points[leg].point->q) || !validity->holdable(points[leg + 1].point->q))
      validity = std::make_shared<HoverValidity>(si, world, plan.required_clearance, payload);
    setup.setStateValidityChecker(validity);
    si->setStateValidityCheckingResolution(std::min(1.0, options.resolution / space->getMaximumExtent()));
    auto motions = std::make_shared<planning::ClearanceMotionValidator>(
        si, validity, planning::displacement_bound(scene, world.model(), options), options.resolution);
    si->setMotionValidator(motions);
    ob::ScopedState<> from(space), to(space);
    planning::from_configuration(points[leg].point->xyz_W, points[leg].point->yaw, points[leg].point->q, from.get());
    planning::from_configuration(points[leg + 1].point->xyz_W, points[leg + 1].point->yaw, points[leg + 1].point->q,
                                 to.get());
    setup.setStartAndGoalStates(from, to);
    setup.setOptimizationObjective(planning::make_objective(options.objective, si));
    setup.setPlanner(planning::make_planner(options.planner, si));

    LegReport report;
    report.leg = static_cast<int>(leg);
    // The budget is the planner's iterations, the same on any machine under any load; the
    // time limit is a safety cap, reported when it is what stopped the planner.
    const auto attempt = [&] {
      ob::IterationTerminationCondition iterations(options.iterations);
      // The time cap is the leg's, over both attempts.
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
      const ob::PlannerTerminationCondition stop = ob::plannerOrTerminationCondition(
          ob::timedPlannerTerminationCondition(std::max(0.0, options.time_limit - elapsed)), iterations);
      const ob::PlannerStatus status = setup.solve(stop);
      report.status = status.asString();
      report.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
      const unsigned used = std::min(iterations.getTimesCalled(), options.iterations);  // the last call stops it
      report.iterations += used;
      report.time_capped = used < options.iterations;
    };
    attempt();
    // Uniform samples rarely land in a narrow passage: a leg they leave unsolved is planned
    // again, a share of its samples from the bridge test (the budget once more).
    if (!report.solved && !report.time_capped && options.bridge_share > 0.0) {
      planning::use_passage_sampler(si, options.bridge_share);
      setup.setPlanner(planning::make_planner(options.planner, si));  // allocates the new sampler
      attempt();
      report.bridge_retry = true;
    }
    report.planning_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    if (!report.solved) {
      plan.legs.push_back(report);
      plan.failure = "leg " + std::to_string(leg) + " (" + points[leg].name + " to " + points[leg + 1].name +
                     "): no collision-free path found " +
                     (report.time_capped ? "before the time cap of " + format(options.time_limit) + " s (after " +
                                               std::to_string(report.iterations) + " of " +
                                               std::to_string(options.iterations) + " iterations)"
                                         : "in " + std::to_string(options.iterations) + " iterations" +
                                               (report.bridge_retry ? " (and " + std::to_string(options.iterations) +
                                                                          " more with bridge-test sampling)"
                                                                    : "")) +
                     " (" + options.planner + " stopped with: " + report.status + ")";
      return plan;
    }
    // The fine check of a path: no robot point moves more than `resolution` between checks
    // near obstacles; the smallest distance met is the leg's clearance.
    const auto fine_check = [&](const og::PathGeometric& p, ClosestPair& closest) {
      for (std::size_t i = 0; i + 1 < p.getStateCount(); ++i)
        if (!motions->check_and_measure(p.getState(i), p.getState(i + 1), closest)) return false;
      return true;
    };
    og::PathGeometric path = setup.getSolutionPath();
    bool valid = false;
    if (options.simplify) {
      og::PathSimplifier simplifier(si);
      og::PathGeometric simplified = path;
      // Fixed sequence, no time budget: deterministic for a seed. (simplifyMax() can loop for
      // tens of seconds on long legs: it repeats until no step improves.)
      simplifier.reduceVertices(simplified);
      simplifier.collapseCloseVertices(simplified);
      simplifier.shortcutPath(simplified);
      simplifier.smoothBSpline(simplified, 3);
      // Every step above keeps only motions the validator passed, which the fine check walks
      // again (PathGeometric::check() would be a third pass: a seventh of the stage on forest);
      // the raw path where it fails anyway.
      ClosestPair closest;
      valid = fine_check(simplified, closest);
      if (valid) {
        path = simplified;
        report.closest = closest;
      }
    }
    if (!valid) valid = fine_check(path, report.closest);
    report.min_clearance = report.closest.found ? report.closest.distance : std::numeric_limits<double>::infinity();
    report.length = path.length();
    report.waypoints = static_cast<int>(path.getStateCount());
    report.planning_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    plan.legs.push_back(report);
    if (!valid) {
      plan.failure = "leg " + std::to_string(leg) + ": the planned path fails the fine check at " +
                     format(options.resolution) + " resolution";
      return plan;
    }
    if (report.min_clearance < plan.min_clearance) {
      plan.min_clearance = report.min_clearance;
      plan.closest = report.closest.found ? describe(report.closest, scene) : "";
    }
    // Waypoints, the leg's first one only for the first leg (legs meet at task points).
    for (std::size_t i = leg == 0 ? 0 : 1; i < path.getStateCount(); ++i) {
      const RobotConfiguration x = planning::to_configuration(path.getState(i), k);
      Waypoint w;
      w.leg = static_cast<int>(leg);
      w.p_WB = x.p_WB;
      const double yaw = std::atan2(x.R_WB(1, 0), x.R_WB(0, 0));
      yaw_unwrapped += std::remainder(yaw - yaw_unwrapped, 2.0 * M_PI);
      w.yaw = yaw_unwrapped;
      w.q = x.q;
      plan.waypoints.push_back(w);
    }
  }
  plan.solved = true;
  return plan;
}

}  // namespace amflat
