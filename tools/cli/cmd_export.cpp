// `amflat export DIR --format px4|ros --out FILE [--joints-out FILE] [--rate HZ] [--scene SCENE]`:
// a plan's exact trajectory (DIR/polynomials.json through the flatness map of the plan's
// scene) as setpoints for PX4 or ROS, at trajectory.csv's rows (checked against them) or
// resampled at --rate.
#include "commands.hpp"

#include "amflat/exports/trajectory_export.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/report/plan_report.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace amflat::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Bad input, its message naming the file or option.
struct ExportInputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The plan's report.json, or null when it is absent and not needed (--scene given).
json read_report(const std::string& dir, bool needed) {
  const std::string path = dir + "/report.json";
  if (!fs::exists(path)) {
    if (!needed) return nullptr;
    throw ExportInputError(path + ": missing (it names the plan's scene file; or give --scene)");
  }
  try {
    json report = json::parse(read_text_file(path, kMaxJsonBytes, "JSON file"));
    if (!report.is_object() || report.value("schema", "") != "amflat.plan")
      throw ExportInputError(path + ": not an amflat plan report (schema amflat.plan)");
    return report;
  } catch (const json::exception& e) {
    throw ExportInputError(path + ": not JSON (" + std::string(e.what()) + ")");
  } catch (const FileReadError& e) {
    throw ExportInputError(e.what());
  }
}

std::string scene_file(const json& report, const std::string& dir) {
  const json* file = report.contains("scene") && report["scene"].is_object() && report["scene"].contains("file")
                         ? &report["scene"]["file"]
                         : nullptr;
  if (!file || !file->is_string() || file->get<std::string>().empty())
    throw ExportInputError(dir + "/report.json: scene.file: missing (give --scene)");
  return file->get<std::string>();
}

// An export time and, at the file's own rows, that row (to check the sample against).
struct ExportPoint {
  double t = 0.0;
  const TrajectorySample* row = nullptr;
};

// The rows, a payload change at an instant (one time on two rows, the state the same on both)
// taken once.
std::vector<ExportPoint> row_points(const std::vector<TrajectorySample>& rows) {
  std::vector<ExportPoint> points;
  for (const TrajectorySample& row : rows)
    if (points.empty() || row.t != points.back().t) points.push_back({row.t, &row});
  return points;
}

// The exact sample against the file's row: the two must be one plan's (the same polynomials,
// the same scene); 1e-9 relative to the values' size, the file's rounding being 1e-17.
void check_row(const exports::ExactSample& s, const TrajectorySample& row, std::size_t index, const std::string& dir) {
  auto differ = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a - b).lpNorm<Eigen::Infinity>() > 1e-9 * (1.0 + b.lpNorm<Eigen::Infinity>());
  };
  const char* what = differ(s.p_WB, row.p_WB) ? "base position"
                     : differ(s.v_W, row.v_W) ? "base velocity"
                     : differ(s.a_W, row.a_W) ? "base acceleration"
                     : differ(s.rpy, row.rpy) ? "attitude"
                     : differ(s.w_B, row.w_B) ? "body rates"
                     : differ(s.q, row.q) || differ(s.dq, row.dq) || differ(s.ddq, row.ddq) ? "joint trajectory"
                                                                                            : nullptr;
  if (what)
    throw ExportInputError(dir + "/trajectory.csv: row " + std::to_string(index + 1) + " (t = " + format_double(row.t) +
                           " s): the " + what + " differs from " + dir +
                           "/polynomials.json mapped through the scene: not the files of one plan, or the scene "
                           "changed since (give the plan's scene with --scene)");
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error_a, error_b;
  const fs::path pa = fs::weakly_canonical(a, error_a), pb = fs::weakly_canonical(b, error_b);
  return !error_a && !error_b && pa == pb;
}

std::unique_ptr<exports::ExportWriter> open_writer(const ExportOptions& o, int dof, double t0) {
  const exports::ExportPaths paths{o.out_path, o.joints_out.empty() ? exports::joints_path_for(o.out_path) : o.joints_out};
  if (same_file(paths.base, paths.joints)) throw ExportInputError("--joints-out " + paths.joints + ": the same file as --out");
  for (const char* input : {"trajectory.csv", "polynomials.json", "report.json"})
    for (const std::string& path : {paths.base, paths.joints})
      if (same_file(path, o.dir + "/" + input))
        throw ExportInputError(path + ": the plan's own " + input + " (the export would replace it)");
  try {
    return o.format == "px4" ? exports::px4_writer(paths, dof, t0) : exports::ros_writer(paths, dof, t0);
  } catch (const FileWriteError& e) {
    throw ExportInputError(std::string("cannot write the export: ") + e.what());
  }
}

struct PlanFiles {
  Scene scene;
  std::string scene_path;
  std::vector<TrajectorySample> rows;
  std::unique_ptr<PolynomialFlatTrajectory> trajectory;
  std::string verdict;  // "" when feasible or unknown
};

PlanFiles read_plan(const ExportOptions& o) {
  std::error_code error;
  if (!fs::is_directory(o.dir, error)) throw ExportInputError(o.dir + ": no such folder (a plan's --out)");
  PlanFiles plan;
  const json report = read_report(o.dir, o.scene_path.empty());
  plan.scene_path = o.scene_path.empty() ? scene_file(report, o.dir) : o.scene_path;
  plan.scene = load_scene_file(plan.scene_path);
  if (report.is_object() && report.value("feasible", true) == false)
    plan.verdict = "infeasible (" + report.value("stage", std::string("?")) + ": " + report.value("failure", std::string()) + ")";
  const std::string trajectory = o.dir + "/trajectory.csv", polynomials = o.dir + "/polynomials.json";
  for (const std::string& path : {trajectory, polynomials})
    if (!fs::exists(path)) throw ExportInputError(path + ": missing (the plan in " + o.dir + " has no trajectory)");
  plan.rows = read_trajectory_csv(trajectory, plan.scene.robot.dof());
  plan.trajectory = std::make_unique<PolynomialFlatTrajectory>(read_polynomials_json(polynomials, plan.scene.robot.dof()));
  return plan;
}

std::vector<ExportPoint> export_points(const ExportOptions& o, const PlanFiles& plan) {
  if (!o.rate) return row_points(plan.rows);
  const double t0 = plan.trajectory->start_time(), t1 = plan.trajectory->end_time();
  const double count = std::floor((t1 - t0) * *o.rate) + 2;
  if (count > static_cast<double>(exports::kMaxExportSamples))
    throw ExportInputError("--rate " + short_number(*o.rate) + " Hz: " + short_number(count) + " samples of the " +
                           short_number(t1 - t0) + " s trajectory, more than " +
                           std::to_string(exports::kMaxExportSamples) + ": choose a lower rate");
  std::vector<ExportPoint> points;
  for (double t : exports::resample_times(t0, t1, *o.rate)) points.push_back({t, nullptr});
  return points;
}

int export_plan(const ExportOptions& o) {
  PlanFiles plan = read_plan(o);
  const std::vector<ExportPoint> points = export_points(o, plan);
  std::unique_ptr<exports::ExportWriter> writer = open_writer(o, plan.scene.robot.dof(), points.front().t);
  exports::ExactSampler sampler(plan.scene, *plan.trajectory);
  for (const ExportPoint& point : points) {
    exports::ExactSample s;
    try {
      s = sampler.at(point.t);
    } catch (const std::runtime_error& e) {
      throw ExportInputError(o.dir + "/polynomials.json: " + e.what());
    }
    if (point.row) check_row(s, *point.row, static_cast<std::size_t>(point.row - plan.rows.data()), o.dir);
    writer->write(s);
  }
  writer->commit();
  if (!plan.verdict.empty()) std::fprintf(stderr, "warning: the plan in %s is %s\n", o.dir.c_str(), plan.verdict.c_str());
  const std::string joints = o.joints_out.empty() ? exports::joints_path_for(o.out_path) : o.joints_out;
  std::printf("%s: %zu samples, t = %s .. %s s (%s) -> %s, %s\n", o.format.c_str(), points.size(),
              short_number(points.front().t).c_str(), short_number(points.back().t).c_str(),
              o.rate ? ("resampled at " + short_number(*o.rate) + " Hz").c_str() : "trajectory.csv's rows",
              o.out_path.c_str(), joints.c_str());
  return kExitOk;
}

}  // namespace

int run_export(const ExportOptions& o) {
  try {
    return export_plan(o);
  } catch (const std::exception& e) {  // every reader names its file (and line, field) in the message
    std::cerr << "error: " << e.what() << "; nothing written\n";
  }
  return kExitBadInput;
}

}  // namespace amflat::cli
