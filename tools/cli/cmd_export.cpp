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

// The rows' times, a payload change at an instant (one time on two rows, the state the same on
// both) taken once.
std::vector<double> row_times(const std::vector<TrajectorySample>& rows) {
  std::vector<double> times;
  for (const TrajectorySample& row : rows)
    if (times.empty() || row.t != times.back()) times.push_back(row.t);
  return times;
}

const TrajectorySample& row_at(const std::vector<TrajectorySample>& rows, double t) {
  return *std::find_if(rows.begin(), rows.end(), [t](const TrajectorySample& r) { return r.t == t; });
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

std::unique_ptr<exports::ExportWriter> open_writer(const ExportOptions& o, int dof, double t0) {
  const exports::ExportPaths paths{o.out_path, o.joints_out.empty() ? exports::joints_path_for(o.out_path) : o.joints_out};
  if (fs::weakly_canonical(paths.base) == fs::weakly_canonical(paths.joints))
    throw ExportInputError("--joints-out " + paths.joints + ": the same file as --out");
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

std::vector<double> export_times(const ExportOptions& o, const PlanFiles& plan) {
  if (!o.rate) return row_times(plan.rows);
  const double t0 = plan.trajectory->start_time(), t1 = plan.trajectory->end_time();
  const double count = std::floor((t1 - t0) * *o.rate) + 2;
  if (count > static_cast<double>(exports::kMaxExportSamples))
    throw ExportInputError("--rate " + short_number(*o.rate) + " Hz: " + short_number(count) + " samples of the " +
                           short_number(t1 - t0) + " s trajectory, more than " +
                           std::to_string(exports::kMaxExportSamples) + ": choose a lower rate");
  return exports::resample_times(t0, t1, *o.rate);
}

int export_plan(const ExportOptions& o) {
  PlanFiles plan = read_plan(o);
  const std::vector<double> times = export_times(o, plan);
  std::unique_ptr<exports::ExportWriter> writer = open_writer(o, plan.scene.robot.dof(), times.front());
  exports::ExactSampler sampler(plan.scene, *plan.trajectory);
  for (std::size_t i = 0; i < times.size(); ++i) {
    exports::ExactSample s;
    try {
      s = sampler.at(times[i]);
    } catch (const std::runtime_error& e) {
      throw ExportInputError(o.dir + "/polynomials.json: " + e.what());
    }
    if (!o.rate) check_row(s, row_at(plan.rows, times[i]), i, o.dir);
    writer->write(s);
  }
  writer->commit();
  if (!plan.verdict.empty()) std::fprintf(stderr, "warning: the plan in %s is %s\n", o.dir.c_str(), plan.verdict.c_str());
  const std::string joints = o.joints_out.empty() ? exports::joints_path_for(o.out_path) : o.joints_out;
  std::printf("%s: %zu samples, t = %s .. %s s (%s) -> %s, %s\n", o.format.c_str(), times.size(),
              short_number(times.front()).c_str(), short_number(times.back()).c_str(),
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
