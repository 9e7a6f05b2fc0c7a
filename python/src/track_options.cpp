#include "track_options.hpp"

#include "keywords.hpp"

#include "amflat/io/sample_spacing.hpp"

#include <cmath>

namespace amflat::python {
namespace {

const Interval kAny{-INFINITY, true, INFINITY, true, ""};
const Interval kNonNegative{0.0, false, INFINITY, true, ""};
const Interval kPositive{0.0, true, INFINITY, true, ""};
const Interval kRate{0.0, false, INFINITY, true, "rad/s"};

ClfQpOptions controller_keywords(Keywords& k, bool paper) {
  ClfQpOptions c = paper ? paper_clf_qp_options() : default_clf_qp_options();
  const std::string objective = k.choice("objective", "", {"paper", "feedforward", "feedback"});
  if (!objective.empty())
    c.objective = objective == "paper"         ? QpObjective::MinimumNormV
                  : objective == "feedforward" ? QpObjective::Feedforward
                                               : QpObjective::FeedbackLinearizing;
  const std::string output = k.choice("output", "", {"position", "momentum"});
  if (!output.empty()) c.clf.output = output == "momentum" ? TrackedOutput::Momentum : TrackedOutput::Position;
  c.clf.epsilon = k.number("epsilon", c.clf.epsilon, kPositive);
  c.thrust_ddot_max = k.number("thrust_ddot_max", c.thrust_ddot_max, kPositive);
  return c;
}

ClosedLoopOptions loop_keywords(Keywords& k, bool paper) {
  ClosedLoopOptions l;
  l.control_rate = k.number("rate", l.control_rate, kAny);
  l.substeps = static_cast<int>(k.whole("substeps", l.substeps, 1, 1000));
  l.hold = k.choice("input_hold", "foh", {"zoh", "foh"}) == "zoh" ? InputHold::ZeroOrder : InputHold::FirstOrderFeedforward;
  l.hold_time = k.number("hold", l.hold_time, kNonNegative);
  l.tolerances.position = k.number("tube_position", l.tolerances.position, {0.0, true, 10.0, false, "m"});
  l.tolerances.angle = k.number("tube_angle", l.tolerances.angle, {0.0, true, M_PI, false, "rad"});
  l.output_dt = k.number("output_dt", l.output_dt, {0.0, true, kMaxSampleSpacing, false, "s"});
  // The paper's controller has no observers unless asked for.
  l.observer_bandwidth = k.number("observer_bandwidth", paper ? 0.0 : l.observer_bandwidth, kRate);
  l.v_observer_bandwidth =
      k.number("disturbance_observer_bandwidth", paper ? 0.0 : l.v_observer_bandwidth, kRate);
  return l;
}

Disturbances disturbance_keywords(Keywords& k, const Model& model) {
  Disturbances d;
  d.mass_error = k.number("mass_error", d.mass_error, kAny);
  d.unknown_payload = k.flag("unknown_payload", d.unknown_payload);
  const std::vector<double> offset = k.numbers("initial_offset");
  for (double v : offset)
    if (!(std::abs(v) <= 100.0))
      throw std::invalid_argument("initial_offset: each value must be finite and at most 100 (m or rad)");
  if (!offset.empty() && static_cast<int>(offset.size()) != 4 + model.dof())
    throw std::invalid_argument("initial_offset needs " + std::to_string(4 + model.dof()) +
                                " values: dx,dy,dz (m), dyaw (rad), dq1..dq" + std::to_string(model.dof()) + " (rad)");
  d.initial_offset = Eigen::Map<const Eigen::VectorXd>(offset.data(), static_cast<Eigen::Index>(offset.size()));
  SensorNoise& n = d.noise;
  n.position = k.number("noise_position", n.position, kNonNegative);
  n.attitude = k.number("noise_attitude", n.attitude, kNonNegative);
  n.velocity = k.number("noise_velocity", n.velocity, kNonNegative);
  n.rate = k.number("noise_rate", n.rate, kNonNegative);
  n.joint = k.number("noise_joint", n.joint, kNonNegative);
  n.joint_rate = k.number("noise_joint_rate", n.joint_rate, kNonNegative);
  d.seed = static_cast<unsigned>(k.whole("seed", d.seed, 0, 4294967295LL));
  return d;
}

}  // namespace

TrackingRunInfo track_call(const Model& model, const py::kwargs& kwargs) {
  Keywords k("track", kwargs);
  TrackingRunInfo info;
  // The paper's controller is a preset: its own settings exclude it, as on the command line.
  const bool paper = k.flag("paper", false);
  if (paper)
    for (const char* name : {"objective", "output", "epsilon"})
      if (kwargs.contains(name)) throw py::value_error(std::string("track(): paper=True excludes ") + name);
  info.controller = controller_keywords(k, paper);
  info.loop = loop_keywords(k, paper);
  info.disturbances = disturbance_keywords(k, model);
  k.finish();
  return info;
}

}  // namespace amflat::python
