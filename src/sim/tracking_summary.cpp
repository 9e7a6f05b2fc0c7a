#include "amflat/sim/tracking_summary.hpp"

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

std::string general(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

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

  // Peak inputs against their limits; the thrust by its nearer bound.
  auto peak = [&](const std::string& name, const std::string& unit, double limit, auto value) {
    InputPeak p{name, unit, 0.0, limit, 0.0};
    for (const UpdateRecord& u : updates) {
      const double v = std::abs(value(u));
      if (v > p.peak) p.peak = v, p.time = u.t;
    }
    s.peaks.push_back(p);
  };
  for (int i = 0; i < k; ++i)
    peak("tau" + std::to_string(i + 1), "N m", model.joints[i].limits.tau_max,
         [i](const UpdateRecord& u) { return u.u_de[i]; });
  const char* base[3] = {"tau_x", "tau_y", "tau_z"};
  for (int i = 0; i < 3; ++i)
    peak(base[i], "N m", model.limits.base_torque_max[i], [i, k](const UpdateRecord& u) { return u.u_de[k + 1 + i]; });
  peak("thrust_max", "N", model.limits.thrust_max, [](const UpdateRecord& u) { return u.thrust; });
  {
    InputPeak low{"thrust_min", "N", model.limits.thrust_min, model.limits.thrust_min, 0.0};
    low.peak = updates.front().thrust;
    for (const UpdateRecord& u : updates)
      if (u.thrust < low.peak) low.peak = u.thrust, low.time = u.t;
    s.peaks.push_back(low);
  }
  peak("thrust_ddot", "N/s^2", controller.thrust_ddot_max, [k](const UpdateRecord& u) { return u.u_de[k]; });

  // Slack, saturation, QP failures.
  int qp_failures = 0;
  for (const UpdateRecord& u : updates) {
    if (u.slack > s.max_slack) s.max_slack = u.slack, s.max_slack_time = u.t;
    if (u.slack > tol.slack * std::max(1.0, u.V)) ++s.relaxed_updates;
    if (u.saturated) ++s.saturated_updates;
    if (!u.qp_ok) ++qp_failures;
    if (u.thrust_clipped) ++s.thrust_clipped_updates;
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
  double tilt = 0.0, tilt_time = 0.0;
  for (const UpdateRecord& u : updates) {
    const double t = std::max(std::abs(u.rpy[0]), std::abs(u.rpy[1]));
    if (t > tilt) tilt = t, tilt_time = u.t;
  }
  if (tilt > model.limits.tilt_max) {
    s.feasible = false;
    s.findings.push_back("tilt reaches " + fixed(tilt) + " rad > tilt_max " + fixed(model.limits.tilt_max) +
                         " rad at t = " + fixed(tilt_time) + " s");
  }
  for (int j = 0; j < k; ++j) {
    const JointLimits& limits = model.joints[j].limits;
    for (const UpdateRecord& u : updates) {
      if (u.q[j] < limits.q_min || u.q[j] > limits.q_max || std::abs(u.dq[j]) > limits.dq_max) {
        s.feasible = false;
        s.findings.push_back("joint " + std::to_string(j + 1) + " leaves its position or rate limits at t = " +
                             fixed(u.t) + " s");
        break;
      }
    }
  }
  for (const InputPeak& p : s.peaks)
    if (std::isfinite(p.limit) && p.name != "thrust_min" && p.limit > 0.0 && p.peak >= 0.95 * p.limit)
      s.findings.push_back(p.name + " reaches " + fixed(100.0 * p.peak / p.limit, 0) + "% of its limit at t = " +
                           fixed(p.time) + " s");
  if (s.saturated_updates > 0)
    s.findings.push_back("an input bound binds on " + std::to_string(s.saturated_updates) + " updates");
  return s;
}

}  // namespace amflat
