#include "commands.hpp"
#include "input_errors.hpp"
#include "output_dir.hpp"

#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/report/plan_html.hpp"
#include "amflat/report/plan_report.hpp"
#include "amflat/report/robustness_report.hpp"
#include "amflat/report/tracking_report.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cstdio>
#include <unistd.h>
#include <filesystem>
#include <sstream>
#include <iostream>

namespace amflat::cli {

constexpr long kMaxTrajectoryRows = 2000000;  // about 1 GB of trajectory.csv

namespace {

void print_result(const PlanResult& r, const std::string& out_dir) {
  std::printf("waypoints: %zu in %zu legs, %.3f s\n", r.waypoints.waypoints.size(), r.waypoints.legs.size(),
              r.times.waypoints);
  const OptimizationResult& o = r.optimization;
  if (o.trajectory)
    std::printf("optimization: %s, %d iterations (%s), %d segments, duration %.3f s, %.3f s (refinement %.3f s, %zu rounds)\n",
                o.status.c_str(), r.optimization_iterations, o.solver.c_str(), o.trajectory->com().segments(), o.duration,
                r.times.optimization, r.times.refinement, r.collision_rounds.empty() ? 0 : r.collision_rounds.size() - 1);
  if (r.audit) {
    const TrajectoryAudit& a = *r.audit;
    std::printf("audit: limits %s, collision %s, dynamics residual %.2e; binding: %s\n", a.within_limits ? "ok" : "VIOLATED",
                a.collision_free ? "free" : "TOO CLOSE", a.dynamics.max_relative_residual, a.binding_constraint.c_str());
  }
  if (r.tracking) {
    const TrackingSummary& t = r.tracking->summary;
    std::printf("tracking: %s", t.feasible ? "within tolerance" : "NOT within tolerance");
    for (const ChannelError& c : t.channels) std::printf(", %s max %.2e %s", c.name.c_str(), c.max, c.unit.c_str());
    std::printf("\n");
  }
  if (r.robustness) {
    const RobustnessResult& b = *r.robustness;
    std::printf("robustness: %s, %s; worst CoM error %.3g m (trial %u), yaw %.3g rad, joints %.3g rad after %.3g s; %.3f s on %d threads\n",
                b.status.c_str(), b.verdict.c_str(), b.worst_com_error, b.worst_com_seed, b.worst_yaw_error,
                b.worst_joint_error, b.settle_time, b.seconds, b.jobs);
  }
  for (const std::string& f : r.audit ? r.audit->findings : std::vector<std::string>{}) std::printf("  %s\n", f.c_str());
  if (!r.fallback.empty()) std::printf("fallback: %s (after %.3f s)\n", r.fallback.c_str(), r.times.first_attempt);
  if (r.feasible)
    std::printf("feasible: %.3f s trajectory, planned in %.3f s -> %s\n", o.duration, r.times.total, out_dir.c_str());
  else
    std::fprintf(stderr, "infeasible (%s): %s\n", r.stage.c_str(), r.failure.c_str());
}

}  // namespace

int run_plan(const PlanCommandOptions& o) {
  Scene scene;
  try {
    scene = load_scene_file(o.scene_path);
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (const std::string problem = prepare_output_dir(o.out_dir); !problem.empty()) {
    std::cerr << "error: --out " << problem << "\n";
    return kExitBadInput;
  }
  PlanReportInfo info;
  info.scene_file = o.scene_path;
  PlanOptions& options = info.options;
  options.planner.planner = o.planner;
  options.planner.time_limit = o.planner_time_limit;
  options.planner.iterations = o.planner_iterations;
  options.planner.bridge_share = o.bridge_share;
  options.planner.seed = o.seed;
  options.optimizer.objective = o.objective;
  options.optimizer.solver = o.solver;
  if (o.time_weight) options.optimizer.time_weight = *o.time_weight;
  if (o.actuator_reserve) options.optimizer.reserves.actuator = *o.actuator_reserve;
  if (o.tilt_reserve) options.optimizer.reserves.tilt = *o.tilt_reserve;
  if (o.joint_rate_reserve) options.optimizer.reserves.joint_rate = *o.joint_rate_reserve;
  options.track = !o.no_track;
  options.motion_clearance = o.motion_clearance;
  options.closed_loop.tolerances.position = o.tube_position;
  options.closed_loop.tolerances.angle = o.tube_angle;
  if (o.travel_weight) options.optimizer.yaw_travel_weight = options.optimizer.joint_travel_weight = *o.travel_weight;
  options.optimizer.print_level = o.ipopt_print_level;
  options.robustness = o.robustness;
  options.threads = o.robustness.jobs;  // --jobs: the dense checks' threads too
  options.robustness.ranges.control_delay = !o.no_control_delay;

  // A progress line on a terminal: the stage under way, overwritten in place.
  const bool terminal = isatty(STDERR_FILENO) != 0;
  if (terminal)
    options.progress = [](const std::string& stage) { std::fprintf(stderr, "\r\033[Kplan: %s ...", stage.c_str()); };
  PlanResult result;
  try {
    result = plan_trajectory(scene, options);
    if (terminal) std::fprintf(stderr, "\r\033[K");
  } catch (const std::exception& e) {
    if (terminal) std::fprintf(stderr, "\r\033[K");
    return report_planning_input_error(o.scene_path, e);
  }

  // All or nothing: a write failure removes the files this run already wrote. An infeasible
  // plan writes what it has, with the verdict in report.json.
  std::vector<std::string> written;
  try {
    std::filesystem::create_directories(o.out_dir);
    const std::string dir = o.out_dir + "/";
    auto output = [&](const std::string& name) { return written.emplace_back(dir + name); };
    for (const char* stale :
         {"waypoints.csv", "trajectory.csv", "flat.csv", "polynomials.json", "tracking.csv", "robustness.csv",
          "report.json", "report.html"})
      std::filesystem::remove(dir + stale);
    if (result.waypoints.solved) write_waypoints_csv(output("waypoints.csv"), result.waypoints, scene.robot.dof());
    if (result.optimization.trajectory && !result.samples.empty()) {
      // Bounded before it is sampled: a long trajectory at a fine --dt would fill memory.
      const double T = result.optimization.trajectory->end_time() - result.optimization.trajectory->start_time();
      const long rows = uniform_steps(T, o.trajectory_dt) + 1;
      if (rows > kMaxTrajectoryRows)
        throw std::invalid_argument("trajectory.csv: " + std::to_string(rows) + " rows at --dt " +
                                    short_number(o.trajectory_dt) + " s for the " + short_number(T) +
                                    " s trajectory, more than " + std::to_string(kMaxTrajectoryRows) +
                                    ": choose a larger --dt");
      write_trajectory_csv(output("trajectory.csv"), sample_trajectory(scene, *result.optimization.trajectory, o.trajectory_dt));
      write_flat_output_csv(output("flat.csv"), sample_flat_outputs(*result.optimization.trajectory, o.trajectory_dt));
      write_text_file(output("polynomials.json"), polynomials_json(scene, *result.optimization.trajectory, result.knots));
    }
    if (result.tracking) write_tracking_csv(output("tracking.csv"), *result.tracking);
    if (result.robustness) write_robustness_csv(output("robustness.csv"), *result.robustness);
    write_text_file(output("report.json"), plan_report_json(info, scene, result));
    write_text_file(output("report.html"), plan_report_html(o.out_dir));
  } catch (const std::exception& e) {
    std::error_code ignored;
    for (const std::string& path : written) std::filesystem::remove(path, ignored);
    std::cerr << "error: " << e.what() << "; no plan files written\n";
    return kExitBadInput;
  }
  print_result(result, o.out_dir);
  return result.feasible ? kExitOk : kExitInfeasible;
}

}  // namespace amflat::cli
