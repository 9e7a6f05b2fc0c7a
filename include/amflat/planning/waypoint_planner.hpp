// Collision-free waypoints in configuration space (base position, yaw, joint angles) for the
// scene's task, one leg between consecutive task points (start, via points, goal), with
// OMPL; OMPL stays inside planners/ (its headers are slow to compile).
//
// A configuration is valid when, at hover (roll = pitch = 0), every robot part keeps
// world.clearance plus an allowance from every obstacle and the arm is free of self-
// collision. The allowance is by default the tilt allowance r_base sin(tilt_max), r_base the
// base shape's horizontal radius: the rim of the base rising and falling as the base tilts up
// to tilt_max when the later dynamic trajectory accelerates. With the optimizer keeping the
// real (tilted, moving) motion clear itself (`plan --motion-clearance`) it is 0.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/model/control_input.hpp"
#include "amflat/scene/scene.hpp"

#include <stdexcept>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace amflat {

constexpr double kMaxPlannerTimeLimit = 3600.0;  // s per leg: time_limit in (0, kMaxPlannerTimeLimit]
constexpr unsigned kMaxPlannerIterations = 100000000;

struct PlannerOptions {
  std::string planner = "rrtconnect";  // see planner_names()
  // The budget per leg: planner iterations (deterministic: the same plan for a seed on any
  // machine, under any load); time_limit is a safety cap, reported when it stops a leg first.
  unsigned iterations = 10000;         // in [1, kMaxPlannerIterations]
  double time_limit = 30.0;            // s per leg
  unsigned seed = 1;                   // > 0; same seed, same plan (every planner but prmstar, whose
                                       // roadmap grows in a thread of its own)
  std::string objective = "length";    // length | clearance
  double yaw_weight = 0.3;             // m of path length per rad of yaw
  double joint_weight = 0.2;           // m of path length per rad of each joint
  double resolution = 0.01;            // m of weighted motion between validity checks
  // m added to world.clearance at planning, in [0, 10]; unset: tilt_allowance(scene).
  std::optional<double> clearance_allowance;
  bool simplify = true;                // OMPL's shortcutting and smoothing, then a re-check
  // A leg that uniform sampling leaves unsolved within `iterations` is planned again with this
  // share of its samples drawn by the bridge test (planners/passage_sampler.hpp): free
  // configurations between two nearby colliding ones, which fill narrow passages such as a
  // window passed with the arm folded. In [0, 0.9]; 0: no second attempt.
  double bridge_share = 0.6;
  // When set, every planned configuration must also be holdable: true for the static hover
  // input (thrust, base and joint torques, with the leg's payload) at the configuration.
  // `amflat plan` passes its limit set's reserved bounds: the optimizer can only slow down,
  // and a slow motion through a configuration the arm cannot hold still is still out of its
  // limits. Legs whose start or end is itself not holdable are planned on clearance alone.
  std::function<bool(const ControlInput& hover, const Eigen::VectorXd& q)> holdable;
};

// Names accepted in PlannerOptions::planner.
std::vector<std::string> planner_names();

// Hover configurations (rows of the waypoint file): leg 0 starts at the task's start.
struct Waypoint {
  int leg = 0;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // m, base origin
  double yaw = 0.0;                                // rad, unwrapped along the plan
  Eigen::VectorXd q;                               // rad
};

struct LegReport {
  int leg = 0;
  bool solved = false;
  std::string status;           // OMPL's planner status
  bool bridge_retry = false;    // planned a second time with bridge-test samples (PlannerOptions::bridge_share)
  double planning_time = 0.0;   // s, wall clock, including simplification and checks
  double length = 0.0;          // the weighted path length (m)
  double min_clearance = 0.0;   // m, along the path at the check resolution
  ClosestPair closest;          // where min_clearance occurs
  int waypoints = 0;
  unsigned iterations = 0;      // the planner's, over both attempts (bridge_retry)
  bool time_capped = false;     // stopped by the time cap before the iteration budget
};

struct WaypointPlan {
  bool solved = false;
  std::string failure;          // why not, naming the leg
  std::vector<Waypoint> waypoints;
  std::vector<LegReport> legs;
  double required_clearance = 0.0;  // m: world.clearance + the planner's allowance
  double min_clearance = 0.0;       // m, over all legs
  std::string closest;              // the pair at min_clearance, described
};

// A task point (start, via point, goal) that is itself invalid: the message names it, the
// problem and the closest obstacle.
class TaskPointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// r_base sin(tilt_max) (m).
double tilt_allowance(const Scene& scene);

// A task point that is invalid at hover: in self-collision, in collision with an obstacle, or
// closer to one than the clearance. The message names the point, the problem and the pair.
struct TaskPointProblem {
  std::string point;    // "task.start", "task.via[2]", "task.goal"
  std::string message;
  int obstacle = -1;    // the obstacle involved (index into scene.world.obstacles), -1: none
};
// Every task point's problem at the clearance (what plan_waypoints refuses first), in task
// order; empty when every one is valid.
std::vector<TaskPointProblem> task_point_problems(const Scene& scene, CollisionChecker& checker, double clearance);

// Throws TaskPointError for an invalid task point and std::invalid_argument for bad options.
// A leg with no path within the time limit is reported in the plan (solved = false).
// `world` is the scene's collision world (built once for every stage: see PlanningProblem);
// each leg's validity checks a copy of it.
WaypointPlan plan_waypoints(const Scene& scene, const CollisionChecker& world, const PlannerOptions& options = {});
WaypointPlan plan_waypoints(const Scene& scene, const PlannerOptions& options = {});

}  // namespace amflat
