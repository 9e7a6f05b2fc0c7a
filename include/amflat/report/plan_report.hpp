// The output files of `amflat plan` and `amflat verify` (schemas in README.md):
//   waypoints.csv    leg, x, y, z, yaw, q1..qk: the planner's hover configurations;
//   trajectory.csv   the trajectory file (io/trajectory_file.hpp) of the optimized trajectory;
//   polynomials.json the piecewise polynomials of the flat outputs, segment times, payloads;
//   report.json      the verdict, every stage's status and times, every constraint's margin.
#pragma once

#include "amflat/plan/plan.hpp"

#include <string>

namespace amflat {

void write_waypoints_csv(const std::string& path, const WaypointPlan& plan, int dof);

std::string polynomials_json(const Scene& scene, const PolynomialFlatTrajectory& trajectory,
                             const std::vector<TrajectoryKnot>& knots);

// A plan's polynomials.json read back into its trajectory (the payloads at its knots
// included), for a robot with `dof` joints. Throws std::invalid_argument naming the file, the
// field and the problem: not JSON, another schema or version, channels that do not match the
// robot, a degree outside [0, 40], a non-positive or non-finite duration, segment start
// times that do not follow from the durations, a coefficient row of the wrong length or not
// finite, a negative payload.
PolynomialFlatTrajectory read_polynomials_json(const std::string& path, int dof);

// 64-bit FNV-1a of a file's bytes, as 16 hex digits (the report names the exact scene file).
std::string file_hash(const std::string& path);

struct PlanReportInfo {
  std::string mode = "plan";  // plan | verify
  std::string scene_file;       // report.json holds both paths made absolute
  std::string trajectory_file;  // verify: the audited file
  PlanOptions options;
};

// The report of a plan (or, for verify, of a result holding only an audit): stages that did
// not run are absent.
std::string plan_report_json(const PlanReportInfo& info, const Scene& scene, const PlanResult& result);
// What `verify` reports (report.json's verify mode): an audit of samples that took `seconds`,
// feasible when within the limits, clear and consistent, else failed at the audit stage.
PlanResult verification_result(TrajectoryAudit audit, std::vector<TrajectorySample> samples, double seconds);

}  // namespace amflat
