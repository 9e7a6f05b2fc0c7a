// `amflat plan` as a library call: from a scene to a verified trajectory.
//
//   0. hover: the hovers the task needs (start, goal, before and after each payload change)
//      within the reserved actuator bounds, checked first: it needs no path;
//   1. waypoints: collision-free hover configurations per task leg (OMPL, planning/);
//   2. knots: the task points pass exactly (hovering at the ends and at payload changes),
//      the planner's waypoints too, their yaw turned the short way where that stays clear and
//      those a straight motion can skip dropped;
//   3. optimization: piecewise-polynomial flat outputs within every limit (Ipopt,
//      optimization/), certified by a fine check of the continuous trajectory;
//   4. collision refinement: the dynamic motion (tilted base, moving arm) checked against the
//      obstacles at collision_dt; each segment that comes closer than world.clearance gets a
//      knot on its planner motion (collision-free at hover) where it came closest and the problem is
//      solved again, for a bounded number of rounds;
//   5. audit: limits, clearance and the dynamics of the trajectory sampled at audit_dt
//      (verification/), against the true limits (without the optimizer's reserve);
//   6. tracking: the CLF-QP tracker on the rigid-body plant at 1 kHz (sim/closed_loop.hpp);
//   7. robustness: seeded closed-loop trials under drawn disturbances (sim/robustness.hpp).
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/planning/waypoint_planner.hpp"
#include "amflat/scene/scene.hpp"
#include "amflat/sim/closed_loop.hpp"
#include "amflat/sim/robustness.hpp"
#include "amflat/verification/trajectory_audit.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace amflat {

struct PlanOptions {
  PlannerOptions planner;
  OptimizerOptions optimizer;
  double collision_dt = 0.002;    // s between dynamic collision checks
  int max_collision_rounds = 6;   // re-solves with knots added where the motion comes too close
  double audit_dt = 0.001;        // s between audited samples
  int audit_clearance_stride = 2; // clearance audited every n-th sample
  bool track = true;              // run the tracker
  // Clearance of the real motion in the optimizer (the default): the planner checks the
  // hover geometry at world.clearance alone (no tilt allowance), the optimizer moves the
  // planner's waypoints (OptimizerOptions::shape_path) and keeps every robot part at its real
  // pose clear of the nearby obstacles through clearance rows, and a segment the motion check
  // finds too close first gets clearance points there, then a knot. Off, the planner inflates
  // every obstacle by tilt_allowance and the optimizer keeps its waypoints (faster, and
  // refuses what the allowance leaves no room for).
  bool motion_clearance = true;  // (a failed attempt falls back to the tilt allowance)
  ClfQpOptions controller = default_clf_qp_options();
  ClosedLoopOptions closed_loop;
  // The robustness trials, after the nominal tracking (not without it); a negative
  // ranges.drag_area is the scene base's (base_drag_area).
  RobustnessOptions robustness;
  // Threads of the dense checks (the optimizer's fine check, the audit's samples; 0: one per
  // core). The robustness trials have their own (robustness.jobs).
  int threads = 0;
  // Called as each stage starts ("waypoints", "optimization", "refinement", "audit",
  // "tracking", "robustness"), and with "fallback" before a fallback attempt: for a progress line.
  std::function<void(const std::string& stage)> progress;
};

// One round of the collision refinement.
struct CollisionRound {
  double min_clearance = 0.0;    // m, over the dynamic motion at collision_dt (0: contact or overlap)
  double time = 0.0;             // s, where
  std::string closest;           // the pair there, described
  std::vector<int> segments;     // segments that came closer than the clearance
  std::vector<double> closest_u; // per such segment, its normalized time of the closest sample
  int knots_added = 0;
};

struct StageTimes {
  double waypoints = 0.0, optimization = 0.0, refinement = 0.0, audit = 0.0, tracking = 0.0, robustness = 0.0,
         total = 0.0;  // s
  // s of the failed motion-clearance attempt before a fallback (in total; the stages are the
  // fallback's); 0 without a fallback.
  double first_attempt = 0.0;
};

struct PlanResult {
  bool feasible = false;
  std::string stage;      // the stage that decided the verdict: "hover", "waypoints", "optimization",
                          // "collision", "audit", "tracking", "robustness", or "" when feasible
  std::string failure;    // why not feasible, naming the constraint
  // Set when the motion-clearance attempt failed and this is the tilt allowance's plan: why
  // the first attempt failed.
  std::string fallback;
  bool hover_checked = false;  // the task's hovers are within the reserved actuator bounds (first stage)
  WaypointPlan waypoints;
  std::vector<TrajectoryKnot> knots;   // of the final solve
  OptimizationResult optimization;     // the final solve (iterations over all rounds below)
  int optimization_iterations = 0;     // Ipopt iterations over every solve, refinement included
  std::vector<CollisionRound> collision_rounds;
  std::optional<TrajectoryAudit> audit;
  std::vector<TrajectorySample> samples;   // the trajectory at audit_dt (flatness-map states, inputs)
  std::optional<ClosedLoopResult> tracking;
  std::optional<RobustnessResult> robustness;  // when the trials ran
  StageTimes times;
};

// s of CPU per solve of a motion-clearance attempt (OptimizerOptions::max_solve_time caps it
// further): one that fails is followed by the tilt allowance's attempt.
inline constexpr double kMotionClearanceSolveTime = 10.0;

// Throws what the stages throw for bad input: TaskPointError for an invalid task point,
// std::invalid_argument for bad options.
PlanResult plan_trajectory(const Scene& scene, const PlanOptions& options = {});

// Which task points must be held still: the rests of a plan (the start, the goal, the via
// points with stop, before and after each payload change), or every task point (each via with
// the payload it leaves with).
enum class HoverPoints { Rests, EveryTaskPoint };

// Every hover at those task points that the actuators cannot hold within the limits less
// the reserves (LimitSet's reserved bounds), one sentence each, starting with the constraint's
// name ("tau2: hovering at task.via[0] (payload 0.5 kg) needs 1.839 N m, beyond ..."); empty
// when every hover is within them. The plan's first stage; check-scene's hover check.
std::vector<std::string> hover_failures(const Scene& scene, const LimitReserves& reserves,
                                       HoverPoints which = HoverPoints::Rests);

// The waypoint planner's options within a plan: options.planner, with every configuration
// held within the optimizer's reserved bounds (PlannerOptions::holdable) unless
// options.planner sets its own.
PlannerOptions waypoint_options(const Scene& scene, const PlanOptions& options);

// The knots for a waypoint plan: task points exact (rests at the ends and at payload changes),
// the other waypoints within the corridor; repeated configurations merged.
std::vector<TrajectoryKnot> knots_from_waypoints(const Scene& scene, const WaypointPlan& plan);

// Yaw turned the short way on each leg between task points, spread along the base's path (or
// done within its first or last half or quarter, where the whole leg does not allow it), when
// the straight hover motions between the knots keep `clearance` that way (the planner's yaw
// is nearly free in its metric and wanders); legs where no such turn is clear stay as planned.
std::vector<TrajectoryKnot> straighten_yaw(const Scene& scene, const std::vector<TrajectoryKnot>& knots, double clearance);
// The same with the plan's collision world (built once per plan).
std::vector<TrajectoryKnot> straighten_yaw(const Scene& scene, CollisionChecker& checker,
                                           const std::vector<TrajectoryKnot>& knots, double clearance);

// The knots without the waypoints that a straight hover motion can skip: from each kept knot,
// the farthest later one (up to the next task point) whose straight motion keeps `clearance`
// at hover (the planner's dense, smoothed paths need far fewer polynomial segments).
std::vector<TrajectoryKnot> sparse_knots(const Scene& scene, const std::vector<TrajectoryKnot>& knots, double clearance);
std::vector<TrajectoryKnot> sparse_knots(const Scene& scene, CollisionChecker& checker,
                                         const std::vector<TrajectoryKnot>& knots, double clearance);

// The flat trajectory sampled at dt through the flatness map (the trajectory file's rows);
// the last sample at its end time, on `threads` threads (0: one per core). Throws
// std::runtime_error at a singular point (the first one).
std::vector<TrajectorySample> sample_trajectory(const Scene& scene, const FlatTrajectory& trajectory, double dt,
                                               int threads = 0);

}  // namespace amflat
