#include "commands.hpp"
#include "input_errors.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/planning/waypoint_planner.hpp"
#include "amflat/report/plan_report.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cstdio>
#include <iostream>

namespace amflat::cli {

int run_waypoints(const WaypointsOptions& o) {
  Scene scene;
  try {
    scene = load_scene_file(o.scene_path);
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  PlannerOptions options;
  options.planner = o.planner;
  options.time_limit = o.time_limit;
  options.iterations = o.iterations;
  options.bridge_share = o.bridge_share;
  options.seed = o.seed;
  options.objective = o.objective;
  if (!o.tilt_allowance) options.clearance_allowance = 0.0;  // as plan plans by default
  WaypointPlan plan;
  try {
    plan = plan_waypoints(scene, options);
  } catch (const std::exception& e) {
    return report_planning_input_error(o.scene_path, e);
  }
  for (const LegReport& leg : plan.legs) {
    if (leg.solved)
      std::printf("leg %d: solved in %.3f s (%u iterations%s), length %.4g, %d waypoints, min clearance %.4g m\n", leg.leg,
                  leg.planning_time, leg.iterations, leg.bridge_retry ? ", the second with bridge-test sampling" : "",
                  leg.length, leg.waypoints, leg.min_clearance);
    else
      std::printf("leg %d: NOT solved in %.3f s (%u iterations%s)\n", leg.leg, leg.planning_time, leg.iterations,
                  leg.time_capped ? ", stopped by the time cap" : "");
  }
  if (!plan.solved) {
    std::cerr << "error: " << plan.failure << "; no waypoint file written\n";
    return kExitInfeasible;
  }
  try {
    write_waypoints_csv(o.out_path, plan, scene.robot.dof());
  } catch (const std::runtime_error& e) {  // CsvError, FileWriteError: both name the file
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  double time = 0.0, length = 0.0;
  for (const LegReport& leg : plan.legs) time += leg.planning_time, length += leg.length;
  std::printf("planned %zu legs in %.3f s: path length %.4g, min clearance %.4g m (%s; required %.4g m) -> %s\n",
              plan.legs.size(), time, length, plan.min_clearance, plan.closest.c_str(), plan.required_clearance,
              o.out_path.c_str());
  return kExitOk;
}

}  // namespace amflat::cli
