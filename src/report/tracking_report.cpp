#include "amflat/report/tracking_report.hpp"

#include "noise_json.hpp"

#include "amflat/model/rotation.hpp"
#include "amflat/io/trajectory_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace amflat {
namespace {

using json = nlohmann::ordered_json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

template <class T>
json optional_number(const std::optional<T>& v) {
  return v ? number_or_null(*v) : json(nullptr);
}

std::vector<std::string> indexed(const std::string& prefix, int dof, const std::string& suffix = "") {
  std::vector<std::string> names;
  for (int i = 1; i <= dof; ++i) names.push_back(prefix + std::to_string(i) + suffix);
  return names;
}

PlotSeries series(const std::string& label, const std::vector<ClosedLoopSample>& samples,
                  double (*value)(const ClosedLoopSample&, int), int index, const std::string& color = "") {
  PlotSeries s;
  s.label = label;
  s.color = color;
  for (const ClosedLoopSample& sample : samples) {
    s.x.push_back(sample.actual.t);
    s.y.push_back(value(sample, index));
  }
  return s;
}

}  // namespace

std::vector<std::string> tracking_extra_columns(int k) {
  std::vector<std::string> c = {"thrust_dot", "thrust_ddot", "cx_d", "cy_d", "cz_d", "yaw_d"};
  for (const std::string& n : indexed("q", k, "_d")) c.push_back(n);
  c.insert(c.end(), {"e_cx", "e_cy", "e_cz", "e_px", "e_py", "e_pz", "e_yaw"});
  for (const std::string& n : indexed("e_q", k)) c.push_back(n);
  c.insert(c.end(), {"V", "V_dot", "slack", "clf_active", "saturated"});
  return c;
}

ExtraColumns tracking_extra_values(const ClosedLoopResult& result) {
  ExtraColumns extra;
  if (!result.samples.empty()) extra.names = tracking_extra_columns(result.samples.front().actual.q.size());
  for (const ClosedLoopSample& s : result.samples) {
    std::vector<double> row = {s.thrust_dot, s.thrust_ddot};
    row.insert(row.end(), s.desired.c[0].data(), s.desired.c[0].data() + 3);
    row.push_back(s.desired.yaw[0]);
    row.insert(row.end(), s.desired.eta[0].data(), s.desired.eta[0].data() + s.desired.eta[0].size());
    row.insert(row.end(), s.errors.com.data(), s.errors.com.data() + 3);
    row.insert(row.end(), s.errors.momentum.data(), s.errors.momentum.data() + 3);
    row.push_back(s.errors.yaw);
    row.insert(row.end(), s.errors.joints.data(), s.errors.joints.data() + s.errors.joints.size());
    row.insert(row.end(), {s.V, s.V_dot, s.slack, s.clf_active ? 1.0 : 0.0, s.saturated ? 1.0 : 0.0});
    extra.rows.push_back(std::move(row));
  }
  return extra;
}

void write_tracking_csv(const std::string& path, const ClosedLoopResult& result) {
  std::vector<TrajectorySample> motion;
  for (const ClosedLoopSample& s : result.samples) motion.push_back(s.actual);
  write_trajectory_csv(path, motion, tracking_extra_values(result));
}

namespace detail {

nlohmann::ordered_json noise_json(const SensorNoise& noise) {
  nlohmann::ordered_json j;
  const std::array<double, 6> values = noise.values();
  for (std::size_t i = 0; i < values.size(); ++i) j[kSensorNoiseKeys[i]] = values[i];
  return j;
}

}  // namespace detail

std::string tracking_json(const TrackingRunInfo& info, const Model& model, const TrackingSummary& s) {
  json j;
  j["schema"] = "amflat.tracking";
  j["version"] = 1;
  j["scene"] = {{"name", info.scene_name}, {"file", info.scene_file}, {"dof", model.dof()}};
  j["trajectory"] = info.trajectory;
  const ClfQpOptions& c = info.controller;
  j["controller"] = {{"output", to_string(c.clf.output)},
                     {"objective", to_string(c.objective)},
                     {"epsilon", c.clf.epsilon},
                     {"q_diagonal", c.clf.q_diagonal.size() ? json(std::vector<double>(c.clf.q_diagonal.data(),
                                                                                        c.clf.q_diagonal.data() +
                                                                                            c.clf.q_diagonal.size()))
                                                             : json("identity")},
                     {"rate_hz", info.loop.control_rate},
                     {"input_hold", to_string(info.loop.hold)},
                     {"substeps", info.loop.substeps},
                     {"observer_bandwidth_rad_per_s", info.loop.observer_bandwidth},
                     {"disturbance_observer_bandwidth_rad_per_s", info.loop.v_observer_bandwidth},
                     {"slack_weight", c.slack_weight},
                     {"thrust_barrier_rate_per_s", c.thrust_barrier_rate},
                     {"thrust_ddot_max", number_or_null(c.thrust_ddot_max)}};
  const Disturbances& d = info.disturbances;
  j["disturbances"] = {
      {"initial_offset", std::vector<double>(d.initial_offset.data(), d.initial_offset.data() + d.initial_offset.size())},
      {"mass_error", d.mass_error},
      {"unknown_payload", d.unknown_payload},
      {"noise", detail::noise_json(d.noise)},
      {"body_mass_errors", d.body_mass_errors},
      {"body_inertia_errors", d.body_inertia_errors},
      {"payload_mass_error", d.payload_mass_error ? json(*d.payload_mass_error) : json(nullptr)},
      {"base_com_offset_m", std::vector<double>(d.base_com_offset_B.data(), d.base_com_offset_B.data() + 3)},
      {"wind", {{"mean_m_per_s", std::vector<double>(d.wind.mean_W.data(), d.wind.mean_W.data() + 3)},
                {"gust_std_m_per_s", d.wind.gust_std},
                {"gust_time_s", d.wind.gust_time},
                {"drag_area_m2", d.wind.drag_area},
                {"air_density_kg_per_m3", d.wind.air_density}}},
      {"motor_lag_s", d.motor_lag},
      {"joint_lag_s", d.joint_lag},
      {"control_delay", d.control_delay},
      {"seed", d.seed}};
  j["completed"] = s.completed;
  j["feasible"] = s.feasible;
  j["failure"] = s.failure.empty() ? json(nullptr) : json(s.failure);
  j["duration_s"] = s.duration;
  j["hold_s"] = info.loop.hold_time;
  j["updates"] = s.updates;
  json channels = json::array();
  for (const ChannelError& ch : s.channels)
    channels.push_back({{"name", ch.name}, {"unit", ch.unit}, {"rms", ch.rms}, {"max", ch.max}, {"final", ch.final}});
  j["errors"] = channels;
  j["tube"] = {{"position_m", info.loop.tolerances.position},
               {"angle_rad", info.loop.tolerances.angle},
               {"entry_time_s", optional_number(s.tube_entry_time)}};
  json peaks = json::array();
  for (const InputPeak& p : s.peaks) {
    json entry = {{"name", p.name}, {"unit", p.unit}, {"peak", p.peak}, {"limit", number_or_null(p.limit)},
                  {"time_s", p.time}};
    // As the audit's usage: 1 at the limit, 0 where the input is unloaded.
    entry["fraction_of_limit"] = std::isfinite(p.limit) ? number_or_null(p.usage) : json(nullptr);
    peaks.push_back(entry);
  }
  j["inputs"] = peaks;
  j["slack"] = {{"max", s.max_slack}, {"time_s", s.max_slack_time}, {"relaxed_updates", s.relaxed_updates}};
  j["saturated_updates"] = s.saturated_updates;
  j["rotor_saturated_updates"] = s.rotor_saturated_updates;
  j["thrust_clipped_updates"] = s.thrust_clipped_updates;
  j["decay_rate"] = {{"guaranteed_per_s", s.guaranteed_rate},
                     {"measured_per_s", optional_number(s.measured_rate)},
                     {"excess", optional_number(s.decay_excess)},
                     {"excess_time_s", s.decay_excess ? json(s.decay_excess_time) : json(nullptr)}};
  j["findings"] = s.findings;
  return j.dump(2) + "\n";
}

Figure tracking_figure(const Model& model, const ClosedLoopResult& r, const std::string& title) {
  const int k = model.dof();
  const auto& S = r.samples;
  Figure f;
  f.title = title;
  f.columns = 2;
  const char* axes[3] = {"x", "y", "z"};

  PlotPanel com{"CoM position error", "t (s)", "m", {}, {}, false};
  for (int i = 0; i < 3; ++i)
    com.series.push_back(series(axes[i], S, [](const ClosedLoopSample& s, int j) { return s.errors.com[j]; }, i));
  PlotPanel angles{"Yaw and joint errors", "t (s)", "rad", {}, {}, false};
  angles.series.push_back(series("yaw", S, [](const ClosedLoopSample& s, int) { return s.errors.yaw; }, 0));
  for (int i = 0; i < k; ++i)
    angles.series.push_back(series("q" + std::to_string(i + 1), S,
                                   [](const ClosedLoopSample& s, int j) { return s.errors.joints[j]; }, i));
  PlotPanel lyapunov{"Lyapunov function V", "t (s)", "V", {}, {}, true};
  lyapunov.series.push_back(series("V", S, [](const ClosedLoopSample& s, int) { return s.V; }, 0));

  PlotPanel thrust{"Thrust", "t (s)", "N", {}, {}, false};
  thrust.series.push_back(series("T", S, [](const ClosedLoopSample& s, int) { return s.actual.thrust; }, 0));
  // Box lines only where the scene gives the box (with rotors alone they are no limit).
  if (model.limits.thrust_given)
    thrust.reference_lines = {{model.limits.thrust_max, "max", ""}, {model.limits.thrust_min, "min", ""}};
  PlotPanel base{"Base torques", "t (s)", "N m", {}, {}, false};
  for (int i = 0; i < 3; ++i)
    base.series.push_back(series(std::string("tau_") + axes[i], S,
                                 [](const ClosedLoopSample& s, int j) { return s.actual.tau_B[j]; }, i));
  // One pair of lines per distinct bound, labelled with its axes.
  for (int i = 0; i < 3 && model.limits.base_torque_given; ++i) {
    const double limit = model.limits.base_torque_max[i];
    bool seen = false;
    for (int j = 0; j < i; ++j) seen |= model.limits.base_torque_max[j] == limit;
    if (seen) continue;
    std::string label;
    for (int j = i; j < 3; ++j)
      if (model.limits.base_torque_max[j] == limit) label += std::string(label.empty() ? "" : ",") + axes[j];
    base.reference_lines.push_back({limit, "|tau_" + label + "| max", "", false});
    base.reference_lines.push_back({-limit, "", "", false});
  }
  PlotPanel joints{"Joint torques", "t (s)", "N m", {}, {}, false};
  for (int i = 0; i < k; ++i) {
    joints.series.push_back(series("tau" + std::to_string(i + 1), S,
                                   [](const ClosedLoopSample& s, int j) { return s.actual.tau_joints[j]; }, i));
    const double limit = model.joints[i].limits.tau_max;
    joints.reference_lines.push_back({limit, "|tau" + std::to_string(i + 1) + "| max", "", false});
    joints.reference_lines.push_back({-limit, "", "", false});
  }
  PlotPanel tilt{"Tilt", "t (s)", "rad", {}, {}, false};
  // The total tilt, the angle tilt_max bounds.
  tilt.series.push_back(series("tilt", S, [](const ClosedLoopSample& s, int) {
    return tilt_from_rpy(s.actual.rpy);
  }, 0));
  tilt.reference_lines = {{model.limits.tilt_max, "tilt_max", "", false}};
  PlotPanel thrust_ddot{"Thrust second derivative (command)", "t (s)", "N/s^2", {}, {}, false};
  thrust_ddot.series.push_back(series("T''", S, [](const ClosedLoopSample& s, int) { return s.thrust_ddot; }, 0));

  f.panels = {com, angles, thrust, base, joints, tilt, lyapunov, thrust_ddot};
  if (k == 0) f.panels.erase(f.panels.begin() + 4);
  return f;
}

}  // namespace amflat
