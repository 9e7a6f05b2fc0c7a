#include "bindings.hpp"
#include "convert.hpp"
#include "plan_options.hpp"
#include "plan_result.hpp"
#include "tables.hpp"

#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/planning/waypoint_planner.hpp"

#include <cmath>
#include <mutex>

namespace amflat::python {
namespace {

constexpr long kMaxTrajectoryRows = 2000000;  // as `amflat plan`: about 1 GB of trajectory.csv

// What a plan call computes without the GIL.
struct PlanOutput {
  PlanResult result;
  std::vector<TrajectorySample> trajectory;  // at the call's dt, as trajectory.csv
  std::vector<FlatOutputSample> flat;        // at the call's dt, as flat.csv
  std::string report;                        // report.json's text
};

void sample_at(const PyScene& scene, const PlanCall& call, PlanOutput& out) {
  if (!out.result.optimization.trajectory || out.result.samples.empty()) return;
  const PolynomialFlatTrajectory& t = *out.result.optimization.trajectory;
  const long rows = uniform_steps(t.end_time() - t.start_time(), call.trajectory_dt) + 1;
  if (rows > kMaxTrajectoryRows)
    throw std::invalid_argument("dt: " + std::to_string(rows) + " rows of the trajectory, more than " +
                                std::to_string(kMaxTrajectoryRows) + ": choose a larger dt");
  out.trajectory = sample_trajectory(scene.scene, t, call.trajectory_dt);
  out.flat = sample_flat_outputs(t, call.trajectory_dt);
}

PlanOutput run_plan(const PyScene& scene, const PlanCall& call) {
  PlanOutput out;
  try {
    out.result = plan_trajectory(scene.scene, call.info.options);
  } catch (const TaskPointError& e) {  // its message names the task field; the CLI adds the file
    throw TaskPointError(scene.path + ": " + e.what());
  }
  sample_at(scene, call, out);
  out.report = plan_report_json(call.info, scene.scene, out.result);
  return out;
}

// One plan at a time in the process: Ipopt's MUMPS and OMPL's seeded random generator are
// process-wide state (a second plan in another thread would make the first unrepeatable).
std::mutex plan_mutex;

PyPlanResult plan(const PyScene& scene, const py::kwargs& kwargs) {
  const PlanCall call = plan_call(scene, kwargs);
  PlanOutput out;
  {
    py::gil_scoped_release release;  // first: a waiting thread must not hold the GIL
    const std::lock_guard<std::mutex> one_at_a_time(plan_mutex);
    out = run_plan(scene, call);
  }
  PyPlanResult r;
  const int dof = scene.scene.robot.dof();
  if (!out.trajectory.empty()) r.trajectory = trajectory_dict(out.trajectory);
  if (!out.flat.empty()) r.flat = flat_output_dict(out.flat, dof);
  if (out.result.tracking) r.tracking = tracking_dict(*out.result.tracking);
  r.report = json_to_python(out.report);
  r.result = std::make_shared<const PlanResult>(std::move(out.result));
  return r;
}

// The exact flat outputs at the given times, as the trajectory's rows are mapped
// (sample_trajectory: at(t) with payload_at(t)), in flat.csv's columns.
py::dict flat_outputs_at(const PyPlanResult& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& times) {
  if (!r.result->optimization.trajectory) throw py::value_error("flat_outputs(): the plan has no trajectory");
  const PolynomialFlatTrajectory& trajectory = *r.result->optimization.trajectory;
  if (times.ndim() != 1) throw py::value_error("flat_outputs(): t must be 1-D");
  std::vector<double> t(times.data(), times.data() + times.size());
  for (double v : t)
    if (!std::isfinite(v)) throw py::value_error("flat_outputs(): t must be finite");
  std::vector<FlatOutputSample> samples;
  {
    py::gil_scoped_release release;
    for (double v : t) samples.push_back({v, trajectory.at(v), trajectory.payload_at(v)});
  }
  return flat_output_dict(samples, trajectory.dof());
}

py::object text_or_none(const std::string& s) { return s.empty() ? py::object(py::none()) : py::object(py::str(s)); }

const char* kPlanDoc = R"(Plans a trajectory for the scene as `amflat plan` does, and returns a PlanResult.

Keywords (the command line's options, with the same defaults and ranges): seed, planner, planner_iterations,
planner_time_limit, objective ("smooth" | "time"), solver ("auto" | "sqp" | "ipopt"), time_weight,
actuator_reserve, tilt_reserve, joint_rate_reserve, travel_weight, dt (s between the rows of .trajectory and .flat,
[0.0001, 0.005], default 0.005), track (bool, default True; False is --no-track), motion_clearance (bool; False is
--tilt-allowance), tube_position, tube_angle, jobs (threads: the trials and the dense checks), trials, mass_error, com_offset, noise_position, noise_attitude,
noise_velocity, noise_rate, noise_joint, noise_joint_rate, wind, turbulence, gust_time, drag_area, motor_lag,
joint_lag, control_delay (bool), min_success, settle_time, progress (callable(stage), called as each stage starts).
An unknown keyword raises TypeError; a value out of range ValueError. The GIL is released while planning.)";

}  // namespace

void bind_plan(py::module_& m) {
  py::class_<PyPlanResult>(m, "PlanResult", "The result of amflat.plan.")
      .def_property_readonly("feasible", [](const PyPlanResult& r) { return r.result->feasible; })
      .def_property_readonly("stage", [](const PyPlanResult& r) { return text_or_none(r.result->stage); },
                             "The stage that decided the verdict, None when feasible.")
      .def_property_readonly("failure", [](const PyPlanResult& r) { return text_or_none(r.result->failure); })
      .def_property_readonly("fallback", [](const PyPlanResult& r) { return text_or_none(r.result->fallback); })
      .def_property_readonly("duration",
                             [](const PyPlanResult& r) -> py::object {
                               const auto& s = r.result->samples;
                               if (s.empty()) return py::none();
                               return py::float_(s.back().t - s.front().t);
                             },
                             "s, as report.json's duration_s; None without a trajectory.")
      .def_readonly("trajectory", &PyPlanResult::trajectory, "trajectory.csv's columns: dict of float64 arrays, or None.")
      .def_readonly("flat", &PyPlanResult::flat, "flat.csv's columns (the flat outputs): dict of float64 arrays, or None.")
      .def_readonly("tracking", &PyPlanResult::tracking, "tracking.csv's columns when tracked, else None.")
      .def_readonly("report", &PyPlanResult::report, "report.json as a dict.")
      .def("flat_outputs", &flat_outputs_at, py::arg("t"),
           "The exact flat outputs (the optimized polynomials) at the times t, in flat.csv's columns, with the payload\n"
           "in effect at each (a change takes effect at its time): flatness_map of them gives the trajectory's rows.\n"
           "Outside the trajectory, its nearer end at rest.")
      .def("__repr__", [](const PyPlanResult& r) {
        return std::string("<amflat.PlanResult ") + (r.result->feasible ? "feasible" : "infeasible (" + r.result->stage + ")") + ">";
      });
  m.def("plan", &plan, py::arg("scene"), kPlanDoc);
}

}  // namespace amflat::python
