#include "amflat/report/robustness_report.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/report/tracking_report.hpp"
#include "noise_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace amflat {

using json = nlohmann::json;

void write_robustness_csv(const std::string& path, const RobustnessResult& r) {
  CsvWriter out(path, {"t", "e_com_max", "e_yaw_max", "e_q_max"});
  const ErrorEnvelope& e = r.envelope;
  for (std::size_t i = 0; i < e.t.size(); ++i) out.write_row({e.t[i], e.com[i], e.yaw[i], e.joint[i]});
  out.commit();
}

namespace {

json ranges_json(const DisturbanceRanges& d) {
  return {{"mass_error", d.mass_error},
          {"com_offset_m", d.com_offset},
          {"noise", json(detail::noise_json(d.noise))},
          {"wind_m_per_s", d.wind},
          {"turbulence", d.turbulence},
          {"gust_time_s", d.gust_time},
          {"drag_area_m2", d.drag_area},
          {"motor_lag_s", d.motor_lag},
          {"joint_lag_s", d.joint_lag},
          {"control_delay", d.control_delay}};
}

json limit_json(const LimitUse& u) {
  return {{"name", u.name}, {"unit", u.unit}, {"usage", u.usage}, {"value", u.value},
          {"limit", u.limit}, {"time_s", u.time}, {"seed", u.seed}};
}

}  // namespace

std::string robustness_json(const RobustnessResult& r) {
  json j;
  j["status"] = r.status;
  j["trials"] = r.trials;
  j["successes"] = r.successes;
  j["success_rate"] = r.success_rate;
  j["min_success"] = r.min_success;
  j["settle_time_s"] = r.settle_time;
  j["tube"] = {{"position_m", r.tube.position}, {"angle_rad", r.tube.angle}};
  j["verdict"] = r.verdict;
  j["worst_errors"] = {{"com_m", r.worst_com_error},
                       {"com_seed", r.worst_com_seed},
                       {"yaw_rad", r.worst_yaw_error},
                       {"joint_rad", r.worst_joint_error}};
  json limits = json::array();
  for (const LimitUse& u : r.worst_limits) limits.push_back(limit_json(u));
  j["worst_usage"] = limits;
  j["failed_seeds"] = r.failed_seeds;
  j["ranges"] = ranges_json(r.ranges);
  json trials = json::array();
  for (const TrialOutcome& o : r.outcomes)
    trials.push_back({{"seed", o.seed},
                      {"success", o.success},
                      {"failure", o.failure.empty() ? json(nullptr) : json(o.failure)},
                      {"com_error_m", o.com_error},
                      {"yaw_error_rad", o.yaw_error},
                      {"joint_error_rad", o.joint_error},
                      {"max_com_error_m", o.max_com_error}});
  j["outcomes"] = trials;
  j["jobs"] = r.jobs;
  j["time_s"] = r.seconds;
  return j.dump(2);
}

PlannedTrials read_planned_trials(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path, kMaxJsonBytes, "report.json");
  } catch (const FileReadError& e) {
    throw std::invalid_argument(std::string(e.what()) + " (the plan's report.json)");
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(path + ": not JSON (" + e.what() + ")");
  }
  auto field = [&](const json& parent, const std::string& prefix, const char* name) -> const json& {
    if (!parent.is_object() || !parent.contains(name))
      throw std::invalid_argument(path + ": " + prefix + name + ": required field is missing" +
                                  (prefix == "stages.robustness." ? " (did the plan run its robustness trials?)" : ""));
    return parent[name];
  };
  auto number = [&](const json& parent, const std::string& prefix, const char* name) {
    const json& v = field(parent, prefix, name);
    if (!v.is_number()) throw std::invalid_argument(path + ": " + prefix + name + ": must be a number");
    return v.get<double>();
  };
  const json& stages = field(j, "", "stages");
  const json& stage = field(stages, "stages.", "robustness");
  const std::string status = stage.value("status", "");
  if (status != "passed" && status != "failed")
    throw std::invalid_argument(path + ": stages.robustness: the plan ran no trials (status " +
                                (status.empty() ? std::string("missing") : status) + ")");
  const std::string s = "stages.robustness.";
  PlannedTrials planned;
  RobustnessOptions& o = planned.options;
  {
    const json& trials = field(stage, s, "trials");
    if (!trials.is_number_integer() || trials.get<long long>() < 0 || trials.get<long long>() > kMaxTrials)
      throw std::invalid_argument(path + ": " + s + "trials: must be a whole number in [0, " + std::to_string(kMaxTrials) + "]");
    o.trials = trials.get<int>();
  }
  o.min_success = number(stage, s, "min_success");
  o.settle_time = number(stage, s, "settle_time_s");
  const json& r = field(stage, s, "ranges");
  const std::string rs = s + "ranges.";
  DisturbanceRanges& d = o.ranges;
  d.mass_error = number(r, rs, "mass_error");
  d.com_offset = number(r, rs, "com_offset_m");
  const json& noise = field(r, rs, "noise");
  const std::string ns = rs + "noise.";
  std::array<double, 6> levels{};
  for (std::size_t i = 0; i < levels.size(); ++i) levels[i] = number(noise, ns, kSensorNoiseKeys[i]);
  d.noise = SensorNoise::from_values(levels);
  d.wind = number(r, rs, "wind_m_per_s");
  d.turbulence = number(r, rs, "turbulence");
  d.gust_time = number(r, rs, "gust_time_s");
  d.drag_area = number(r, rs, "drag_area_m2");
  d.motor_lag = number(r, rs, "motor_lag_s");
  d.joint_lag = number(r, rs, "joint_lag_s");
  const json& delay = field(r, rs, "control_delay");
  if (!delay.is_boolean()) throw std::invalid_argument(path + ": " + rs + "control_delay: must be true or false");
  d.control_delay = delay.get<bool>();
  // The tube the trials kept (older reports: the default).
  if (stage.contains("tube")) {
    const json& tube = stage["tube"];
    planned.tube.position = number(tube, s + "tube.", "position_m");
    planned.tube.angle = number(tube, s + "tube.", "angle_rad");
    if (!(planned.tube.position > 0.0) || !(planned.tube.angle > 0.0) || !std::isfinite(planned.tube.position) ||
        !std::isfinite(planned.tube.angle))
      throw std::invalid_argument(path + ": " + s + "tube: must be positive and finite");
  }
  try {
    check_robustness_options(o);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": stages.robustness: " + e.what());
  }
  return planned;
}

}  // namespace amflat
