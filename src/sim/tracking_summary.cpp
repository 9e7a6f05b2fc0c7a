#include "amflat/sim/tracking_summary.hpp"

#include "number_text.hpp"

#include "amflat/model/rotation.hpp"
#include "amflat/limits/limit_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace amflat {
namespace {

std::string fixed(double v, int digits = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

using detail::general;

struct Channel {
  std::string name, unit;
  double tolerance;  // of the tube; 0: not part of it
  double (*get)(const TrackingErrors&, int);
  int index;
};

std::vector<Channel> channels(int k, const TrackingTolerances& tol) {
  std::vector<Channel> c;
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    c.push_back({std::string("com_") + axes[i], "m", tol.position,
                 [](const TrackingErrors& e, int j) { return e.com[j]; }, i});
  for (int i = 0; i < 3; ++i)
    c.push_back({std::string("momentum_") + axes[i], "kg m/s", 0.0,
                 [](const TrackingErrors& e, int j) { return e.momentum[j]; }, i});
  c.push_back({"yaw", "rad", tol.angle, [](const TrackingErrors& e, int) { return e.yaw; }, 0});
  for (int i = 0; i < k; ++i)
    c.push_back({"q" + std::to_string(i + 1), "rad", tol.angle,
                 [](const TrackingErrors& e, int j) { return e.joints[j]; }, i});
  return c;
}

// The transient: from the start while V > 1e-6 V0, before the first payload event.
std::size_t transient_end(const std::vector<UpdateRecord>& updates) {
  const double V0 = updates.front().V;
  std::size_t n = 0;
  while (n < updates.size() && updates[n].V > 1e-6 * V0 && !(n > 0 && updates[n].payload_event)) ++n;
  return n;
}

// -d ln V / dt by least squares over the transient; none when the run starts on the trajectory.
std::optional<double> measured_rate(const std::vector<UpdateRecord>& updates, std::size_t n) {
  if (n < 3 || !(updates.front().V > 1e-12)) return std::nullopt;
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double t0 = updates.front().t;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = updates[i].t - t0, y = std::log(updates[i].V);
    st += t, sy += y, stt += t * t, sty += t * y;
  }
  const double denom = n * stt - st * st;
  if (!(denom > 0.0)) return std::nullopt;
  return -(n * sty - st * sy) / denom;
}

}  // namespace

TrackingSummary summarize_tracking(const Model& model, const Clf& clf, const ClfQpOptions& controller,
                                   const std::vector<UpdateRecord>& updates, const TrackingTolerances& tol) {
  TrackingSummary s;
  const int k = model.dof();
  s.guaranteed_rate = clf.rate;
  s.updates = static_cast<int>(updates.size());
  if (updates.empty()) return s;
  s.duration = updates.back().t - updates.front().t;

  // Errors per channel and the tube: the last update outside it.
  const std::vector<Channel> list = channels(k, tol);
  std::vector<double> sum_sq(list.size(), 0.0);
  s.channels.resize(list.size());
  long last_outside = -1;
  for (std::size_t i = 0; i < updates.size(); ++i) {
    bool inside = true;
    for (std::size_t c = 0; c < list.size(); ++c) {
      const double e = std::abs(list[c].get(updates[i].errors, list[c].index));
      sum_sq[c] += e * e;
      s.channels[c].max = std::max(s.channels[c].max, e);
      if (list[c].tolerance > 0.0 && !(e <= list[c].tolerance)) inside = false;
    }
    if (!inside) last_outside = static_cast<long>(i);
  }
  for (std::size_t c = 0; c < list.size(); ++c) {
    s.channels[c].name = list[c].name;
    s.channels[c].unit = list[c].unit;
    s.channels[c].rms = std::sqrt(sum_sq[c] / updates.size());
    s.channels[c].final = std::abs(list[c].get(updates.back().errors, list[c].index));
  }
  if (last_outside < 0) s.tube_entry_time = updates.front().t;
  else if (last_outside + 1 < static_cast<long>(updates.size())) s.tube_entry_time = updates[last_outside + 1].t;

  // The LimitSet's limits over the run (the true limits: the reserve was the feedback's).
  const LimitSet limits(model, LimitReserves{0.0, 0.0, 0.0});
  const std::size_t n_limits = limits.limits().size();
  std::vector<double> worst_margin(n_limits, std::numeric_limits<double>::infinity()), worst_value(n_limits, 0.0),
      worst_time(n_limits, 0.0);
  Eigen::VectorXd values;
  LimitSample sample;  // reused: its vectors keep their storage (p_WB and rotors stay unset)
  for (const UpdateRecord& u : updates) {
    sample.thrust = u.thrust;
    sample.tau_B = u.u_de.tail<3>();
    sample.tau_joints = u.u_de.head(k);
    sample.cos_tilt = cos_tilt_from_rpy(u.rpy);
    sample.w_B = u.w_B;
    sample.v_W = u.v_W;
    sample.q = u.q;
    sample.dq = u.dq;
    sample.ddq.setZero(k);  // not recorded: the joint accelerations are not checked here
    limits.evaluate(sample, false, values);
    for (std::size_t l = 0; l < n_limits; ++l) {
      const double margin = limits.margin(static_cast<int>(l), values[static_cast<Eigen::Index>(l)], false);
      if (margin < worst_margin[l])
        worst_margin[l] = margin, worst_value[l] = values[static_cast<Eigen::Index>(l)], worst_time[l] = u.t;
    }
  }
  std::vector<std::string> limit_findings;
  for (std::size_t l = 0; l < n_limits; ++l) {
    const Limit& limit = limits.limits()[l];
    const bool input = is_input_limit(limit.id.kind);
    const double usage = std::max(0.0, 1.0 - worst_margin[l] / limit.scale);
    if (input) {
      const bool lower = limit.side == BoundSide::Lower;
      s.peaks.push_back({limit.name, limit.unit, lower ? worst_value[l] : std::abs(worst_value[l]), limit.limit,
                         worst_time[l], lower, usage});
    } else if (limit.id.kind != LimitKind::JointAcceleration) {  // not recorded
      const bool lower = limit.side == BoundSide::Lower;
      // A one-sided bound (a joint's range) keeps its sign; a symmetric one is a magnitude.
      const bool one_sided = lower || limit.id.kind == LimitKind::JointMax;
      s.state_limits.push_back({limit.name, limit.unit, one_sided ? worst_value[l] : std::abs(worst_value[l]), limit.limit,
                                worst_time[l], lower, usage});
    }
    if (!input && worst_margin[l] < -limits.tolerance(static_cast<int>(l), false)) {
      s.feasible_limits = false;
      limit_findings.push_back(limit.name + ": " + limit.label + " reaches " + general(worst_value[l]) + " " + limit.unit +
                               ", beyond its limit " + general(limits.signed_bound(static_cast<int>(l), worst_value[l], false)) +
                               " " + limit.unit + ", at t = " + fixed(worst_time[l]) + " s");
    }
  }
  {
    InputPeak p{"thrust_ddot", "N/s^2", 0.0, controller.thrust_ddot_max, 0.0, false, 0.0};
    for (const UpdateRecord& u : updates)
      if (std::abs(u.u_de[k]) > p.peak) p.peak = std::abs(u.u_de[k]), p.time = u.t;
    p.usage = std::isfinite(p.limit) && p.limit > 0.0 ? p.peak / p.limit : 0.0;
    s.peaks.push_back(p);
  }

  // Slack, saturation, QP failures.
  int qp_failures = 0;
  for (const UpdateRecord& u : updates) {
    if (u.slack > s.max_slack) s.max_slack = u.slack, s.max_slack_time = u.t;
    if (u.slack > tol.slack * std::max(1.0, u.V)) ++s.relaxed_updates;
    if (u.saturated) ++s.saturated_updates;
    if (!u.qp_ok) ++qp_failures;
    if (u.thrust_clipped) ++s.thrust_clipped_updates;
    if (u.rotors_saturated) ++s.rotor_saturated_updates;
  }
  const std::size_t n = transient_end(updates);
  s.measured_rate = measured_rate(updates, n);
  if (s.measured_rate) {
    double worst = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < n; ++i) {
      const double excess = std::log(updates[i].V / updates.front().V) + clf.rate * (updates[i].t - updates.front().t);
      if (excess > worst) worst = excess, s.decay_excess_time = updates[i].t;
    }
    if (n > 1) s.decay_excess = worst;
  }

  // The verdict and its reasons.
  s.feasible = true;
  if (qp_failures > 0) {
    s.feasible = false;
    s.completed = false;
    s.failure = "the QP failed on " + std::to_string(qp_failures) + " updates";
    s.findings.push_back(s.failure);
  }
  if (s.relaxed_updates > 0) {
    s.feasible = false;
    s.findings.push_back("the CLF decay could not be met within the input limits on " +
                         std::to_string(s.relaxed_updates) + " of " + std::to_string(s.updates) +
                         " updates (max slack " + general(s.max_slack) + " at t = " + fixed(s.max_slack_time) + " s)");
  }
  if (s.thrust_clipped_updates > 0) {
    s.feasible = false;
    s.findings.push_back("the thrust reached its bound (clipped) on " + std::to_string(s.thrust_clipped_updates) +
                         " updates");
  }
  if (s.decay_excess && *s.decay_excess > 0.05)
    s.findings.push_back("V decays slower than the guaranteed rate: ln V exceeds the bound by " +
                         general(*s.decay_excess) + " at t = " + fixed(s.decay_excess_time) + " s");
  if (!s.tube_entry_time) {
    s.feasible = false;
    s.findings.push_back("the errors do not settle inside the tube (" + general(tol.position) + " m, " +
                         general(tol.angle) + " rad) by the end");
  }
  if (s.rotor_saturated_updates > 0) {
    s.feasible = false;
    s.findings.push_back("the rotors could not produce the commanded thrust and torques (clipped per rotor) on " +
                         std::to_string(s.rotor_saturated_updates) + " updates");
  }
  if (!s.feasible_limits) s.feasible = false;
  s.findings.insert(s.findings.end(), limit_findings.begin(), limit_findings.end());
  for (const InputPeak& p : s.peaks)
    if (std::isfinite(p.limit) && p.usage >= 0.95)
      s.findings.push_back(p.name + " reaches " + fixed(100.0 * p.usage, 0) + "% of its limit at t = " + fixed(p.time) +
                           " s");
  if (s.saturated_updates > 0)
    s.findings.push_back("an input bound binds on " + std::to_string(s.saturated_updates) + " updates");
  return s;
}

}  // namespace amflat
