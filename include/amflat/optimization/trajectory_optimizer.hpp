// Trajectory optimization over piecewise-polynomial flat outputs (Ipopt).
//
// Parametrization: the CoM c in Hermite segments of degree 9 (continuous to c^(4), so thrust,
// body rates and torques are continuous) and yaw and the joints in Hermite segments of degree
// 5 (continuous to the 2nd derivative), through every knot exactly. Rest knots (start, goal,
// payload changes) are hovers: the CoM of the reference configuration (jumping across a
// payload change), derivatives zero. The decision variables are the segment durations; for
// each choice the other knots' derivatives are the minimum-snap ones (closed form), whose
// exact sensitivity to the durations makes the Jacobians exact.
//
// Objective: sum over segments of w_c int |c^(4)|^2 + w_yaw int yaw'''^2 + w_q int |eta'''|^2
// plus time_weight times the duration (objective "smooth"), or the duration with a small
// smoothness regularization (objective "time").
//
// Constraints at collocation points: the rows of the scene's LimitSet (limits/limit_set.hpp)
// at its reserved bounds, through the exact flatness map with its exact Jacobian.
// After a solve every limit is checked on the audit's time grid (multiples of check_dt and
// every knot), by the same evaluation the audit uses; where it violates a bound,
// collocation points are added there and the problem is solved again, max_refinements times;
// a violation left after that is cleared by stretching every duration uniformly (up to 20 %),
// or the result is not converged.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/limits/limit_set.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <optional>
#include <utility>
#include <string>
#include <vector>

namespace amflat {

// A configuration the trajectory passes: the hover configuration (base origin, yaw, joints)
// whose CoM is the knot's CoM.
struct TrajectoryKnot {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // m, base origin in W
  double yaw = 0.0;                                // rad, unwrapped: consecutive knots turn the short way
  Eigen::VectorXd q;                               // rad
  double payload = 0.0;                            // kg carried from this knot on
  bool rest = false;   // a hover (required where the payload changes, and at both ends)
  bool exact = false;  // a task point (kept by knot reduction); every knot is passed exactly
  int leg = 0;         // task leg the knot starts (for reports)
};

// How far any robot point moves, at most, on the straight hover motion from a to b (m):
// |dp| + reach (|dyaw| + |dq|_1), reach from robot_reach.
double knot_motion(const TrajectoryKnot& a, const TrajectoryKnot& b, double reach);

// The ranges of the user-facing options (the CLI checks them with these).
constexpr double kMaxTimeWeight = 1e9;        // time_weight in [0, kMaxTimeWeight]

struct OptimizerOptions {
  std::string objective = "smooth";  // smooth | time
  // The Lagrangian's Hessian: "bfgs", a dense damped BFGS kept by the NLP (few variables:
  // the durations and the moving via points' CoMs), or Ipopt's "limited-memory" one.
  std::string hessian = "bfgs";
  // The solver: "sqp", the dense SQP (few variables, many rows: one dense QP per iteration);
  // "ipopt"; or "auto", the SQP and, where it does not solve, Ipopt on the same problem.
  std::string solver = "auto";
  // The SQP's Hessian on a cold solve: the objective's own (exact; the rows' curvature
  // added by rank-one updates), or false: damped BFGS from a scaled identity (see
  // SqpOptions::structured). Several times fewer iterations where the objective's curvature
  // dominates; plan() retries a structured attempt that does not converge without it.
  bool structured_hessian = true;
  double time_weight = 2000.0;        // cost per second of duration (objective "smooth")
  double snap_weight = 1.0;          // on int |c^(4)|^2 dt, (m/s^4)^2 s
  double yaw_jerk_weight = 1.0;      // on int yaw'''^2 dt
  double joint_jerk_weight = 1.0;    // on int |eta'''|^2 dt
  double time_regularization = 1e-7; // objective "time": weight of the smoothness terms
  // Path shaping: the knots that are neither task points nor rests (the planner's waypoints)
  // have their CoM, yaw and joints as decision variables, the CoM within knot_move of the
  // waypoint's (per axis), the yaw within knot_yaw_move, the joints within their limits.
  bool shape_path = false;
  double knot_move = 0.5;             // m
  double knot_yaw_move = 0.75;        // rad
  // Travel: weight per rad^2 of each step between consecutive knots, in yaw and in every joint.
  double yaw_travel_weight = 10.0;
  double joint_travel_weight = 10.0;
  // Clearance rows (with a collision checker): a segment whose ends' hover configurations have
  // an obstacle within world.clearance + clearance_horizon + half its motion (+ a free end's
  // move) gets clearance points; at each point, the (part, obstacle) pairs within
  // world.clearance + clearance_horizon of where the start trajectory has the part (the base,
  // and each link as its covering spheres) enter one row per part, and each self pair that
  // close one row of its own.
  double clearance_horizon = 0.3;     // m
  // The SQP picks a point's pairs again (a Verlet list) at an iterate where a part may have
  // moved more than clearance_horizon - clearance_margin from where they were picked: an
  // obstacle the start trajectory kept far from, but the solve runs into, gets its row in the
  // same solve. false: the start trajectory's pairs only (the caller's motion check finds
  // such an obstacle after the solve, and a re-solve adds points there; Ipopt's solves always).
  bool update_pairs = true;
  // A part's row is the smooth minimum of its pairs' margins (Kreisselmeier-Steinhauser):
  // -s log(sum exp(-margin_i / s)), at most the least margin, and within s log(n) of it
  // for n pairs at the same margin; it is smooth where the least margin changes pairs.
  double clearance_smoothing = 0.003; // m, s
  // Such a segment's clearance points are at most this far apart along its motion, and
  // their rows ask for world.clearance + clearance_margin: the motion between two points
  // dips below the points' separations by a little (second order in the spacing).
  double clearance_spacing = 0.1;     // m
  double clearance_margin = 0.01;     // m
  // What the plan keeps free of each limit for the tracking feedback (see LimitSet).
  LimitReserves reserves;
  double min_segment_time = 0.05;    // s
  double max_segment_time = 120.0;   // s
  int collocation_per_segment = 6;  // points per segment, ends included
  double check_dt = 1e-3;            // s, the fine check after each solve
  int threads = 0;                   // of the fine check; 0: one per core
  int max_refinements = 4;           // re-solves with added collocation points
  int max_iterations = 1500;         // Ipopt iterations per solve
  double max_solve_time = 30.0;      // s of CPU per solve
  double tolerance = 1e-4;           // Ipopt's (scaled) tolerance
  bool derivative_test = false;      // run Ipopt's first-order derivative checker (tests)
  int print_level = 0;               // Ipopt's output level
  std::string output_file;           // Ipopt's log (file_print_level 5 at least), empty: none
};

// The worst value of a limit along the trajectory, from the fine check (against the
// reserved bound).
struct BoundViolation {
  std::string constraint;  // the limit's name (LimitSet): "thrust_max", "tilt", "q1_min", "rotor3_max", ..
  LimitId id;
  double value = 0.0;      // at the worst sample
  double bound = 0.0;      // the reserved bound it is measured against (signed like value)
  double time = 0.0;       // s
  double excess = 0.0;     // how far beyond the bound (> 0 is a violation), in the limit's unit
  double slack = 0.0;      // margin over the limit's scale (< 0 beyond the bound)
};

// A solve's collocation points (segment, normalized time), in the order of its rows, and
// Ipopt's multipliers of those rows (LimitSet::rows() per point). A solve started from it
// gives each of its rows the multipliers at the same point, zero where there is none.
struct SolverWarmStart {
  std::vector<std::pair<int, double>> points;
  Eigen::VectorXd row_multipliers;
  // The SQP's Hessian approximation and merit penalty at the end of the solve: a later solve
  // with the same variables (the same knots, rows added) starts from them.
  Eigen::MatrixXd sqp_hessian;
  double sqp_penalty = 0.0;
};

struct OptimizationResult {
  bool converged = false;        // Ipopt solved, and the fine check found no violation
  // The last solve's solver ("sqp" or "ipopt") and its final status ("SQP_Solved",
  // "Solve_Succeeded", ... ; after an SQP that did not solve, Ipopt's with the SQP's in
  // brackets) or why not.
  std::string solver;
  std::string status;
  int iterations = 0;            // Ipopt iterations over all solves
  int solves = 0;
  int collocation_points = 0;    // in the last solve
  double solve_time = 0.0;       // s, wall clock over all solves
  double cost = 0.0;             // objective of the last solve
  double duration = 0.0;         // s, total
  std::optional<PolynomialFlatTrajectory> trajectory;  // absent when no solve produced one
  std::vector<double> knot_times;                      // s
  // > 1 when the refinement rounds left a violation between collocation points and every
  // duration was stretched by this factor to clear it (at most 1.2).
  double stretch = 1.0;
  std::vector<BoundViolation> violations;  // from the last fine check (bounds with the reserve)
  // The robot's limit with the least slack at the fine check (the one that limits the trajectory).
  BoundViolation tightest;
  // The collocation points the fine check added (segment, normalized time), to carry into a
  // later solve on refined knots.
  std::vector<std::pair<int, double>> added_points;
  // The last solve's points and multipliers: a later solve on refined knots starts from them
  // (with the points mapped to its segments).
  SolverWarmStart last_solve;
  // The knots as solved: a free knot's CoM, yaw and joints are the solution's, its p_WB the
  // base origin there (of the trajectory's real, tilted pose).
  std::vector<TrajectoryKnot> knots;
  // Clearance rows in the last solve; pairs that overlapped at the start are left out (to the
  // caller's collision check).
  int clearance_rows = 0;
  int overlapping_pairs = 0;
};

// Throws std::invalid_argument naming the first option out of range ("time_weight must be ...").
void validate_optimizer_options(const OptimizerOptions& options);

// start_durations: the first solve's durations (empty: initial_durations); extra_points:
// collocation points (segment, normalized time) added to the regular ones; checker: the
// scene's collision world, for clearance rows of the real motion (none without), at points
// clearance_spacing apart and at clearance_points. Throws
// std::invalid_argument on ill-posed knots (fewer than 2, the ends not at rest, a
// payload change off a rest knot, joint counts) or options.
OptimizationResult optimize_trajectory(const Scene& scene, const std::vector<TrajectoryKnot>& knots,
                                       const OptimizerOptions& options = {},
                                       const std::vector<double>& start_durations = {},
                                       const std::vector<std::pair<int, double>>& extra_points = {},
                                       const SolverWarmStart* warm_start = nullptr,
                                       CollisionChecker* checker = nullptr,
                                       const std::vector<std::pair<int, double>>& clearance_points = {});

// Initial segment durations: the shortest rest-to-rest move time within modest peaks (a
// third of the thrust margin above hover for the CoM, half the joint rate limits, 1 rad/s of
// yaw), at least options.min_segment_time.
std::vector<double> initial_durations(const Scene& scene, const std::vector<TrajectoryKnot>& knots,
                                      const OptimizerOptions& options = {});

}  // namespace amflat
