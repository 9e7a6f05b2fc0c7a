// amflat.track: `amflat track --plan DIR` as a call, on a PlanResult or a plan's folder.
#include "bindings.hpp"
#include "convert.hpp"
#include "plan_result.hpp"
#include "tables.hpp"
#include "track_options.hpp"

#include "amflat/report/plan_report.hpp"

#include <filesystem>

namespace amflat::python {
namespace {

struct PyTrackResult {
  bool feasible = false;
  py::object summary;  // tracking.json as a dict
  py::object samples;  // tracking.csv's columns
};

// The desired trajectory and how tracking.json names it.
struct Desired {
  PolynomialFlatTrajectory trajectory;
  std::string name;
};

Desired desired_from(const PyScene& scene, const py::object& plan) {
  if (py::isinstance<PyPlanResult>(plan)) {
    const PlanResult& r = *plan.cast<const PyPlanResult&>().result;
    if (!r.optimization.trajectory) throw py::value_error("track(): the plan has no trajectory (" + r.failure + ")");
    return {*r.optimization.trajectory, "the optimized trajectory"};
  }
  if (!py::isinstance<py::str>(plan) && !py::hasattr(plan, "__fspath__"))
    throw py::type_error("track(): plan must be an amflat.PlanResult or the folder `amflat plan --out` wrote");
  const std::string file = (plan.cast<std::filesystem::path>() / "polynomials.json").string();
  py::gil_scoped_release release;
  try {
    return {read_polynomials_json(file, scene.scene.robot.dof()), file};
  } catch (const std::invalid_argument& e) {  // as `amflat track --plan` words it
    throw std::invalid_argument(std::string("plan: ") + e.what());
  }
}

PyTrackResult track(const PyScene& scene, const py::object& plan, const py::kwargs& kwargs) {
  const Model model = make_model(scene.scene);
  TrackingRunInfo info = track_call(model, kwargs);
  const Desired desired = desired_from(scene, plan);
  info.scene_name = scene.scene.name;
  info.scene_file = scene.path;
  info.trajectory = desired.name;
  ClosedLoopResult result;
  std::string summary;
  {
    py::gil_scoped_release release;
    result = simulate_closed_loop(model, desired.trajectory, info.controller, info.loop, info.disturbances);
    summary = tracking_json(info, model, result.summary);
  }
  return {result.summary.feasible, json_to_python(summary), tracking_dict(result)};
}

const char* kTrackDoc = R"(Flies a plan closed-loop as `amflat track --plan DIR` does: the CLF-QP tracker on the rigid-body
plant. plan: an amflat.PlanResult or the folder `amflat plan --out` wrote (its polynomials.json). Undisturbed with
the defaults it reproduces the plan's own tracking stage. Keywords (the command line's options): rate, paper (bool),
objective ("paper" | "feedforward" | "feedback"), output ("position" | "momentum"), epsilon, thrust_ddot_max,
observer_bandwidth, disturbance_observer_bandwidth, hold, tube_position, tube_angle, input_hold ("foh" | "zoh"),
substeps, output_dt, mass_error, unknown_payload (bool), initial_offset (dx, dy, dz, dyaw, dq1..dqk), noise_position,
noise_attitude, noise_velocity, noise_rate, noise_joint, noise_joint_rate, seed.
Returns a TrackResult: .feasible, .summary (tracking.json as a dict), .samples (tracking.csv's columns).
The GIL is released while flying.)";

}  // namespace

void bind_track(py::module_& m) {
  py::class_<PyTrackResult>(m, "TrackResult", "The result of amflat.track.")
      .def_readonly("feasible", &PyTrackResult::feasible)
      .def_readonly("summary", &PyTrackResult::summary, "tracking.json as a dict.")
      .def_readonly("samples", &PyTrackResult::samples, "tracking.csv's columns: dict of float64 arrays.")
      .def("__repr__", [](const PyTrackResult& r) {
        return std::string("<amflat.TrackResult ") + (r.feasible ? "feasible" : "not feasible") + ">";
      });
  m.def("track", &track, py::arg("scene"), py::arg("plan"), kTrackDoc);
}

}  // namespace amflat::python
