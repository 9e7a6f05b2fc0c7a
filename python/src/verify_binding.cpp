// amflat.verify: `amflat verify --out report.json` as a call.
#include "bindings.hpp"
#include "convert.hpp"
#include "keywords.hpp"

#include "amflat/report/plan_report.hpp"
#include "amflat/verification/trajectory_audit.hpp"

#include <chrono>
#include <utility>
#include <cmath>
#include <filesystem>

namespace amflat::python {
namespace {

// The trajectory as given: a path (read as `amflat verify` reads it) or a dict of columns.
struct TrajectoryInput {
  std::string path;  // empty for a dict
  CsvTable table;    // the dict's columns
};

TrajectoryInput trajectory_input(const py::object& trajectory) {
  TrajectoryInput in;
  if (py::isinstance<py::dict>(trajectory)) {
    in.table = dict_to_table(trajectory, "trajectory");
  } else if (py::isinstance<py::str>(trajectory) || py::hasattr(trajectory, "__fspath__")) {
    in.path = trajectory.cast<std::filesystem::path>().string();
  } else {
    throw py::type_error("verify(): trajectory must be a dict of columns or a path to a trajectory file");
  }
  return in;
}

// As run_verify: the audit, the verdict and report.json's text.
std::string audit_report(const PyScene& scene, const TrajectoryInput& in, const AuditOptions& options) {
  const int dof = scene.scene.robot.dof();
  const std::vector<TrajectorySample> samples =
      in.path.empty() ? trajectory_from_table(in.table, dof) : read_trajectory_csv(in.path, dof);
  const auto start = std::chrono::steady_clock::now();
  TrajectoryAudit audit;
  try {
    audit = audit_trajectory(scene.scene, samples, options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument((in.path.empty() ? in.table.source : in.path) + ": " + e.what());
  }
  const PlanResult result = verification_result(
      std::move(audit), samples, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  PlanReportInfo info;
  info.mode = "verify";
  info.scene_file = scene.path;
  info.trajectory_file = in.path;
  return plan_report_json(info, scene.scene, result);
}

py::object verify(const PyScene& scene, const py::object& trajectory, const py::kwargs& kwargs) {
  Keywords k("verify", kwargs);
  AuditOptions options;
  options.clearance = k.number("clearance", options.clearance, {0.0, false, INFINITY, true, "m"});
  k.finish();
  const TrajectoryInput in = trajectory_input(trajectory);
  std::string report;
  {
    py::gil_scoped_release release;
    report = audit_report(scene, in, options);
  }
  return json_to_python(report);
}

const char* kVerifyDoc = R"(Audits a trajectory against the scene as `amflat verify` does: every limit, the clearance, the
dynamic consistency. trajectory: a dict of 1-D arrays named as trajectory.csv's columns (PlanResult.trajectory is
one), or the path of a trajectory file. Keyword: clearance (m; default the scene's world.clearance).
Returns report.json of `amflat verify --out` as a dict (feasible, stages.audit, constraints, findings, ...).
A table that does not read raises amflat.CsvError (a ValueError), naming the column and the row.)";

}  // namespace

void bind_verify(py::module_& m) {
  m.def("verify", &verify, py::arg("scene"), py::arg("trajectory"), kVerifyDoc);
}

}  // namespace amflat::python
