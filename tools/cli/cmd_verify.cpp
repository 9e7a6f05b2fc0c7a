#include "commands.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/report/plan_report.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <chrono>
#include <utility>
#include <cstdio>
#include <iostream>

namespace amflat::cli {

int run_verify(const VerifyOptions& o) {
  Scene scene;
  std::vector<TrajectorySample> samples;
  try {
    scene = load_scene_file(o.scene_path);
    samples = read_trajectory_csv(o.trajectory_path, scene.robot.dof());
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const CsvError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  AuditOptions options;
  if (o.clearance) options.clearance = *o.clearance;
  const auto start = std::chrono::steady_clock::now();
  TrajectoryAudit audit;
  try {
    audit = audit_trajectory(scene, samples, options);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << o.trajectory_path << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  const PlanResult result = verification_result(
      std::move(audit), samples, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  const TrajectoryAudit& a = *result.audit;
  if (!o.out_path.empty()) {
    PlanReportInfo info;
    info.mode = "verify";
    info.scene_file = o.scene_path;
    info.trajectory_file = o.trajectory_path;
    try {
      write_text_file(o.out_path, plan_report_json(info, scene, result));
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  for (const ConstraintMargin& c : a.constraints)
    std::printf("%-16s worst %12.6g %-6s limit %12.6g  margin %12.6g  at t = %.3f s\n", c.name.c_str(), c.worst,
                c.unit.c_str(), c.limit, c.margin, c.time);
  std::printf("dynamics: relative residual %.3e at t = %.3f s; velocity mismatch %.3e, acceleration mismatch %.3e\n",
              a.dynamics.max_relative_residual, a.dynamics.time, a.dynamics.max_velocity_mismatch,
              a.dynamics.max_acceleration_mismatch);
  for (const std::string& f : a.findings) std::printf("  %s\n", f.c_str());
  std::printf("%s: limits %s, collision %s, dynamics %s\n", result.feasible ? "feasible" : "infeasible",
              a.within_limits ? "ok" : "VIOLATED", a.collision_free ? "free" : "TOO CLOSE",
              a.consistent ? "consistent" : "INCONSISTENT");
  return result.feasible ? kExitOk : kExitInfeasible;
}

}  // namespace amflat::cli
