#include "plan_options.hpp"

#include "keywords.hpp"

#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/planning/waypoint_planner.hpp"

#include <climits>
#include <cmath>

namespace amflat::python {
namespace {

Interval closed(double low, double high, const std::string& unit = "") { return {low, false, high, false, unit}; }
Interval half_open(double low, double high, const std::string& unit = "") { return {low, false, high, true, unit}; }

void planner_keywords(Keywords& k, PlannerOptions& p) {
  p.planner = k.choice("planner", p.planner, planner_names());
  p.iterations = static_cast<unsigned>(k.whole("planner_iterations", p.iterations, 1, kMaxPlannerIterations));
  p.time_limit = k.number("planner_time_limit", p.time_limit, {0.0, true, kMaxPlannerTimeLimit, false, "s"});
  p.seed = static_cast<unsigned>(k.whole("seed", p.seed, 1, UINT_MAX));
}

void optimizer_keywords(Keywords& k, OptimizerOptions& o) {
  o.objective = k.choice("objective", o.objective, {"smooth", "time"});
  o.solver = k.choice("solver", o.solver, {"auto", "sqp", "ipopt"});
  o.time_weight = k.number("time_weight", o.time_weight, closed(0.0, kMaxTimeWeight));
  o.reserves.actuator = k.number("actuator_reserve", o.reserves.actuator, half_open(0.0, kMaxReserve));
  o.reserves.tilt = k.number("tilt_reserve", o.reserves.tilt, half_open(0.0, kMaxReserve));
  o.reserves.joint_rate = k.number("joint_rate_reserve", o.reserves.joint_rate, half_open(0.0, kMaxReserve));
  if (const auto w = k.number("travel_weight", closed(0.0, 1e6))) o.yaw_travel_weight = o.joint_travel_weight = *w;
}

// The robustness stage's ranges: plan's --mass-error, --wind, ... as keywords.
void robustness_keywords(Keywords& k, RobustnessOptions& r) {
  r.trials = static_cast<int>(k.whole("trials", r.trials, 0, kMaxTrials));
  r.jobs = static_cast<int>(k.whole("jobs", r.jobs, 1, 1024));  // absent: one per core (0)
  r.min_success = k.number("min_success", r.min_success, closed(0.0, 1.0));
  r.settle_time = k.number("settle_time", r.settle_time, closed(0.0, 1e4, "s"));
  DisturbanceRanges& d = r.ranges;
  d.mass_error = k.number("mass_error", d.mass_error, closed(0.0, 0.9));
  d.com_offset = k.number("com_offset", d.com_offset, closed(0.0, 1.0, "m"));
  d.noise.position = k.number("noise_position", d.noise.position, closed(0.0, 10.0, "m"));
  d.noise.attitude = k.number("noise_attitude", d.noise.attitude, closed(0.0, 10.0, "rad"));
  d.noise.velocity = k.number("noise_velocity", d.noise.velocity, closed(0.0, 10.0, "m/s"));
  d.noise.rate = k.number("noise_rate", d.noise.rate, closed(0.0, 10.0, "rad/s"));
  d.noise.joint = k.number("noise_joint", d.noise.joint, closed(0.0, 10.0, "rad"));
  d.noise.joint_rate = k.number("noise_joint_rate", d.noise.joint_rate, closed(0.0, 10.0, "rad/s"));
  d.wind = k.number("wind", d.wind, closed(0.0, 50.0, "m/s"));
  d.turbulence = k.number("turbulence", d.turbulence, closed(0.0, 2.0));
  d.gust_time = k.number("gust_time", d.gust_time, closed(1e-3, 1e3, "s"));
  d.drag_area = k.number("drag_area", d.drag_area, {0.0, false, 100.0, false, "m^2"});
  d.motor_lag = k.number("motor_lag", d.motor_lag, closed(0.0, 1.0, "s"));
  d.joint_lag = k.number("joint_lag", d.joint_lag, closed(0.0, 1.0, "s"));
  d.control_delay = k.flag("control_delay", d.control_delay);
}

void progress_keyword(Keywords& k, PlanCall& call) {
  const std::optional<py::object> f = k.object("progress");
  if (!f || f->is_none()) return;
  if (!PyCallable_Check(f->ptr())) throw py::type_error("plan(): progress must be callable");
  call.progress = std::make_shared<py::function>(py::reinterpret_borrow<py::function>(*f));
  call.info.options.progress = [progress = call.progress](const std::string& stage) {
    py::gil_scoped_acquire acquire;  // called from the plan, which runs without the GIL
    (*progress)(stage);
  };
}

}  // namespace

PlanCall plan_call(const PyScene& scene, const py::kwargs& kwargs) {
  PlanCall call;
  call.info.scene_file = scene.path;
  PlanOptions& o = call.info.options;
  Keywords k("plan", kwargs);
  planner_keywords(k, o.planner);
  optimizer_keywords(k, o.optimizer);
  call.trajectory_dt = k.number("dt", call.trajectory_dt, closed(1e-4, 0.005, "s"));
  o.track = k.flag("track", o.track);
  o.motion_clearance = k.flag("motion_clearance", o.motion_clearance);
  o.closed_loop.tolerances.position = k.number("tube_position", o.closed_loop.tolerances.position, {0.0, true, 10.0, false, "m"});
  o.closed_loop.tolerances.angle = k.number("tube_angle", o.closed_loop.tolerances.angle, {0.0, true, M_PI, false, "rad"});
  robustness_keywords(k, o.robustness);
  o.threads = o.robustness.jobs;  // as plan --jobs: the dense checks' threads too
  progress_keyword(k, call);
  k.finish();
  return call;
}

}  // namespace amflat::python
