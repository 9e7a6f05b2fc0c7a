#include "amflat/report/plan_html.hpp"

#include "amflat/model/rotation.hpp"
#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/sample_spacing.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/limits/limit_set.hpp"
#include "amflat/report/scene_3d.hpp"
#include "amflat/report/scene_view.hpp"
#include "amflat/report/svg_plot.hpp"
#include "amflat/scene/scene.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

using json = nlohmann::json;

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(const json& value, int digits = 4) {
  if (!value.is_number()) return "&#8212;";
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out.precision(digits);
  out << value.get<double>();
  return out.str();
}

// An SVG document as an inline element (no XML declaration).
std::string inline_svg(const std::string& svg) {
  const auto start = svg.find("<svg");
  return start == std::string::npos ? svg : svg.substr(start);
}

// A JSON value quoted in a message, cut to 40 characters; an array or object is named by its
// size, not dumped (dumping recurses: a deeply nested value would overflow the stack).
std::string quote(const json& value) {
  if (value.is_array() || value.is_object()) {
    const std::size_t n = value.size();
    return std::string(value.is_array() ? "an array of " : "an object of ") + std::to_string(n) +
           (value.is_array() ? " element" : " field") + (n == 1 ? "" : "s");
  }
  const std::string text = value.dump();
  return text.size() > 40 ? text.substr(0, 37) + "..." : text;
}

json read_json(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw std::runtime_error(path + ": is a directory, not a JSON report");
  if (!std::filesystem::exists(path, error)) throw std::runtime_error(path + ": cannot be read (no such file)");
  const std::string text = read_text_file(path, kMaxJsonBytes, "JSON report");  // FileReadError is a runtime_error
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not a JSON report (" + std::string(e.what()) + ")");
  }
}

// The fields of report.json this page reads, with their types: a report of another schema or
// version, or a damaged one, is refused naming the field, never drawn half.
class ReportCheck {
 public:
  ReportCheck(const json& report, std::string path) : report_(report), path_(std::move(path)) {}

  void run() const {
    if (!report_.is_object()) throw std::runtime_error(path_ + ": expected a JSON object (an amflat.plan report), got " + quote(report_));
    // Compared in place, never copied with value(): copying a value recurses as dumping does.
    if (!(report_.contains("schema") && report_["schema"] == "amflat.plan"))
      fail("schema", "expected \"amflat.plan\", got " + got("schema"));
    if (!(report_.contains("version") && report_["version"] == 1))
      fail("version", "expected 1 (the version this amflat reads), got " + got("version"));
    const json& scene = field(report_, "scene", "scene", json::value_t::object);
    if (!scene.contains("file") || !scene["file"].is_string() || scene["file"].get<std::string>().empty())
      fail("scene.file", "expected the scene file's path, got " + (scene.contains("file") ? quote(scene["file"]) : "nothing"));
    field(report_, "feasible", "feasible", json::value_t::boolean);
    for (const char* key : {"mode", "stage", "failure", "fallback", "trajectory_file"}) optional_string(report_, key, key);
    if (report_.contains("mode") && report_["mode"] != "plan" && report_["mode"] != "verify")
      fail("mode", "expected \"plan\" or \"verify\", got " + got("mode"));
    number_or_null(report_, "duration_s", "duration_s");
    if (report_.contains("times_s")) check_times();
    if (report_.contains("constraints")) check_constraints();
    if (report_.contains("findings")) check_findings();
    if (report_.contains("stages")) check_stages();
    if (report_.contains("robot")) check_robot();
    if (report_.contains("clearance")) check_clearance();
  }

  // The times the page reads: each stage's wall time (stages_table) and the total (summary).
  static constexpr const char* kTimes[] = {"waypoints", "optimization", "refinement", "audit", "tracking", "total"};

 private:
  [[noreturn]] void fail(const std::string& name, const std::string& problem) const {
    throw std::runtime_error(path_ + ": " + name + ": " + problem);
  }
  std::string got(const char* key) const { return report_.contains(key) ? quote(report_[key]) : "nothing"; }

  const json& field(const json& parent, const char* key, const std::string& name, json::value_t type) const {
    if (!parent.contains(key)) fail(name, "required field is missing");
    const json& value = parent[key];
    const bool ok = type == json::value_t::number_float ? value.is_number() : value.type() == type;
    if (!ok) fail(name, std::string("expected ") + json(type).type_name() + ", got " + quote(value));
    return value;
  }
  void optional_string(const json& parent, const char* key, const std::string& name) const {
    if (parent.contains(key) && !parent[key].is_string() && !parent[key].is_null())
      fail(name, "expected a text or null, got " + quote(parent[key]));
  }
  void number_or_null(const json& parent, const char* key, const std::string& name) const {
    if (!parent.contains(key)) fail(name, "required field is missing");
    if (!parent[key].is_number() && !parent[key].is_null()) fail(name, "expected a number or null, got " + quote(parent[key]));
  }
  void check_times() const {
    const json& times = field(report_, "times_s", "times_s", json::value_t::object);
    for (const auto& [stage, seconds] : times.items())
      if (!seconds.is_number()) fail("times_s." + stage, "expected a number, got " + quote(seconds));
    for (const char* key : kTimes)
      if (!times.contains(key)) fail(std::string("times_s.") + key, "required field is missing");
  }
  void check_findings() const {
    const json& findings = field(report_, "findings", "findings", json::value_t::array);
    for (std::size_t i = 0; i < findings.size(); ++i)
      if (!findings[i].is_string()) fail("findings[" + std::to_string(i) + "]", "expected a text, got " + quote(findings[i]));
  }
  void check_stages() const {
    for (const auto& [stage, value] : field(report_, "stages", "stages", json::value_t::object).items()) {
      if (!value.is_object()) fail("stages." + stage, "expected an object, got " + quote(value));
      field(value, "status", "stages." + stage + ".status", json::value_t::string);
      if (stage == "optimization" && value.contains("converged"))
        field(value, "converged", "stages.optimization.converged", json::value_t::boolean);
    }
  }
  void check_robot() const {
    const json& robot = field(report_, "robot", "robot", json::value_t::object);
    for (const char* key : {"total_mass_kg", "hover_thrust_max_payload_N", "thrust_max_N"})
      field(robot, key, std::string("robot.") + key, json::value_t::number_float);
    const json& dof = field(robot, "dof", "robot.dof", json::value_t::number_float);
    const double n = dof.get<double>();
    if (!(n >= 0 && n <= kMaxArmJoints && n == std::floor(n)))
      fail("robot.dof", "expected a whole number of joints from 0 to " + std::to_string(kMaxArmJoints) + ", got " + quote(dof));
  }
  // The clearance the plan was held to (the clearance plot's required line).
  void check_clearance() const {
    const json& clearance = report_["clearance"];
    if (clearance.is_null()) return;
    if (!clearance.is_object()) fail("clearance", "expected an object or null, got " + quote(clearance));
    number_or_null(clearance, "required_m", "clearance.required_m");
  }
  void check_constraints() const {
    const json& list = field(report_, "constraints", "constraints", json::value_t::array);
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string name = "constraints[" + std::to_string(i) + "]";
      if (!list[i].is_object()) fail(name, "expected an object, got " + quote(list[i]));
      for (const char* key : {"name", "unit"}) field(list[i], key, name + "." + key, json::value_t::string);
      for (const char* key : {"worst", "limit", "margin", "usage", "time_s"}) number_or_null(list[i], key, name + "." + key);
    }
  }

  const json& report_;
  std::string path_;
};

// Tracking ran (and wrote tracking.csv) unless its stage says it did not.
bool tracking_ran(const json& report) {
  if (!report.contains("stages") || !report["stages"].contains("tracking")) return false;
  const std::string status = report["stages"]["tracking"]["status"];
  return status != "not_run" && status != "skipped";
}

bool present(const std::string& path) {
  std::error_code error;
  return std::filesystem::exists(std::filesystem::symlink_status(path, error));
}

// The columns of tracking.csv the page plots; its times as the trajectory file's.
CsvTable read_tracking_csv(const std::string& path) {
  CsvTable table = read_csv(path);
  for (const char* name : {"t", "e_cx", "e_cy", "e_cz", "e_yaw"}) table.column(name);
  if (table.rows.empty()) throw CsvError(path + ": no samples (only a header)");
  check_uniform_times(table, "t", kMaxSampleSpacing);
  return table;
}

PlotSeries series(const std::string& label, const std::vector<double>& t, const std::vector<double>& y) {
  PlotSeries s;
  s.label = label;
  s.x = t;
  s.y = y;
  return s;
}

std::vector<ReferenceLine> symmetric(double limit, const std::string& label) {
  return {{limit, label, "", true}, {-limit, "-" + label, "", true}};
}

// The scene's limit of `id` (the limit set's, without reserve), when the scene has it.
std::optional<double> scene_limit(const LimitSet& limits, LimitId id) {
  const int i = limits.find(id);
  if (i < 0) return std::nullopt;
  return limits.limits()[static_cast<std::size_t>(i)].limit;
}

std::vector<ReferenceLine> symmetric_if(const std::optional<double>& limit, const std::string& label) {
  return limit ? symmetric(*limit, label) : std::vector<ReferenceLine>{};
}

// The body rates (B) against body_rate_roll_pitch, which bounds |(w_x, w_y)| (its value as the
// limit set evaluates it), and body_rate_yaw, where the scene has them.
std::vector<PlotPanel> body_rate_panels(const LimitSet& limits, const std::vector<TrajectorySample>& samples) {
  const int roll_pitch = limits.find({LimitKind::BodyRateRollPitch, 0});
  std::vector<double> t, w[3], norm;
  Eigen::VectorXd values;
  for (const TrajectorySample& s : samples) {
    t.push_back(s.t);
    for (int a = 0; a < 3; ++a) w[a].push_back(s.w_B[a]);
    if (roll_pitch >= 0) {
      limits.evaluate(limit_sample(s), false, values);
      norm.push_back(values[roll_pitch]);
    }
  }
  PlotPanel rp{"body rates roll, pitch", "t (s)", "rad/s", {series("wx", t, w[0]), series("wy", t, w[1])},
               symmetric_if(scene_limit(limits, {LimitKind::BodyRateRollPitch, 0}), "limit"), false};
  if (roll_pitch >= 0) rp.series.push_back(series("|(wx, wy)|", t, norm));
  return {rp, {"body rate yaw", "t (s)", "rad/s", {series("wz", t, w[2])},
               symmetric_if(scene_limit(limits, {LimitKind::BodyRateYaw, 0}), "limit"), false}};
}

Figure limits_figure(const Scene& scene, const LimitSet& limits, const std::vector<TrajectorySample>& samples) {
  const int k = scene.robot.dof();
  const std::size_t n_rotors = samples.empty() ? 0 : static_cast<std::size_t>(samples.front().rotors.size());
  std::vector<double> t, thrust, tilt;
  std::vector<std::vector<double>> tau_B(3), tau(k), rotors(n_rotors);
  for (const TrajectorySample& s : samples) {
    t.push_back(s.t);
    thrust.push_back(s.thrust);
    tilt.push_back(tilt_from_rpy(s.rpy));
    for (std::size_t r = 0; r < n_rotors && static_cast<std::size_t>(s.rotors.size()) == n_rotors; ++r)
      rotors[r].push_back(s.rotors[static_cast<Eigen::Index>(r)]);
    for (int a = 0; a < 3; ++a) tau_B[a].push_back(s.tau_B[a]);
    for (int j = 0; j < k; ++j) tau[j].push_back(s.tau_joints[j]);
  }
  const ActuatorLimits& l = scene.robot.limits;
  Figure f;
  f.title = scene.name + ": inputs and attitude against their limits";
  f.columns = 2;
  // Box lines only where the scene gives the box (with rotors alone they are no limit).
  f.panels.push_back({"thrust", "t (s)", "N", {series("T", t, thrust)},
                      l.thrust_given ? std::vector<ReferenceLine>{{l.thrust_min, "thrust_min", "", true},
                                                                  {l.thrust_max, "thrust_max", "", true}}
                                     : std::vector<ReferenceLine>{},
                      false});
  if (n_rotors > 0 && rotors.front().size() == t.size()) {
    std::vector<PlotSeries> lines;
    for (std::size_t r = 0; r < n_rotors; ++r) lines.push_back(series("rotor" + std::to_string(r + 1), t, rotors[r]));
    double low = scene.robot.rotors.front().thrust_min, high = scene.robot.rotors.front().thrust_max;
    for (const RotorDescription& d : scene.robot.rotors) low = std::min(low, d.thrust_min), high = std::max(high, d.thrust_max);
    f.panels.push_back({"rotor thrusts", "t (s)", "N", lines, {{low, "min", "", true}, {high, "max", "", true}}, false});
  }
  f.panels.push_back({"tilt", "t (s)", "rad", {series("tilt", t, tilt)}, {{l.tilt_max, "tilt_max", "", true}}, false});
  for (PlotPanel& p : body_rate_panels(limits, samples)) f.panels.push_back(std::move(p));
  const char* axes[3] = {"tau_x", "tau_y", "tau_z"};
  for (int a = 0; a < 3; ++a)
    f.panels.push_back({std::string("base torque ") + axes[a], "t (s)", "N m", {series(axes[a], t, tau_B[a])},
                        l.base_torque_given ? symmetric(l.base_torque_max[a], "limit") : std::vector<ReferenceLine>{},
                        false});
  for (int j = 0; j < k; ++j)
    f.panels.push_back({"joint " + std::to_string(j + 1) + " torque", "t (s)", "N m",
                        {series("tau" + std::to_string(j + 1), t, tau[j])},
                        symmetric(scene.robot.arm.links[j].limits.tau_max, "limit"), false});
  return f;
}

// Each joint's angle and, beside it, its rate against the limit set's rate limit.
Figure joints_figure(const Scene& scene, const LimitSet& limits, const std::vector<TrajectorySample>& samples) {
  Figure f;
  f.title = scene.name + ": joint angles and rates against their limits";
  f.columns = 2;
  std::vector<double> t;
  for (const TrajectorySample& s : samples) t.push_back(s.t);
  for (int j = 0; j < scene.robot.dof(); ++j) {
    std::vector<double> q, dq;
    for (const TrajectorySample& s : samples) q.push_back(s.q[j]), dq.push_back(s.dq[j]);
    const std::string name = std::to_string(j + 1);
    const JointLimits& jl = scene.robot.arm.links[j].limits;
    f.panels.push_back({"joint " + name + " angle", "t (s)", "rad", {series("q" + name, t, q)},
                        {{jl.q_min, "q_min", "", true}, {jl.q_max, "q_max", "", true}}, false});
    f.panels.push_back({"joint " + name + " rate", "t (s)", "rad/s", {series("dq" + name, t, dq)},
                        symmetric_if(scene_limit(limits, {LimitKind::JointRate, j}), "dq_max"), false});
  }
  return f;
}

// A marker at each payload change of the samples (at the first sample with the new payload):
// "grasp 0.5 kg" when it grows, "release" when it drops to nothing ("release 0.2 kg" otherwise).
std::vector<XMarker> payload_markers(const std::vector<TrajectorySample>& samples) {
  std::vector<XMarker> markers;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double before = samples[i - 1].payload, after = samples[i].payload;
    if (after == before) continue;
    const std::string change = number(json(std::abs(after - before)), 3) + " kg";
    markers.push_back({samples[i].t, after > before ? "grasp " + change : after == 0.0 ? "release" : "release " + change,
                       after > before ? "#1a7f37" : "#b42318"});
  }
  return markers;
}

// The required line is the clearance the plan was held to (report.json's clearance.required_m),
// drawn only when the report has it.
Figure clearance_figure(const Scene& scene, const std::vector<TrajectorySample>& samples, const CsvTable* tracking,
                        const std::optional<double>& required) {
  Figure f;
  f.title = scene.name + ": clearance and tracking";
  f.columns = 2;
  if (!scene.world.obstacles.empty() || !scene.world.maps.empty()) {
    CollisionChecker checker(scene);
    std::vector<double> t, d;
    for (const TrajectorySample& s : samples) {
      const RigidBodyState x = rigid_body_state(s);
      t.push_back(s.t);
      d.push_back(std::max(0.0, checker.obstacle_separation({x.p_WB, x.R_WB, x.q})));
    }
    f.panels.push_back({"clearance to the obstacles", "t (s)", "m", {series("distance", t, d)},
                        required ? std::vector<ReferenceLine>{{*required, "required", "", true}} : std::vector<ReferenceLine>{},
                        false});
  }
  if (tracking) {
    const CsvTable& table = *tracking;
    std::vector<double> t;
    for (const auto& row : table.rows) t.push_back(row[table.column("t")]);
    PlotPanel position{"CoM tracking error", "t (s)", "m", {}, {}, false};
    PlotPanel angles{"yaw and joint tracking errors", "t (s)", "rad", {}, {}, false};
    for (const std::string& name : table.header) {
      if (name.rfind("e_c", 0) != 0 && name != "e_yaw" && name.rfind("e_q", 0) != 0) continue;
      std::vector<double> y;
      for (const auto& row : table.rows) y.push_back(row[table.column(name)]);
      (name.rfind("e_c", 0) == 0 ? position : angles).series.push_back(series(name, t, y));
    }
    f.panels.push_back(position);
    f.panels.push_back(angles);
  }
  return f;
}

std::optional<double> required_clearance(const json& report) {
  if (!report.contains("clearance") || !report["clearance"].is_object() || !report["clearance"].contains("required_m") ||
      !report["clearance"]["required_m"].is_number())
    return std::nullopt;
  return report["clearance"]["required_m"].get<double>();
}

// The robustness trials: their figures, the worst use of each limit, and the envelopes of the
// errors over the trials against the tube (robustness.csv).
bool robustness_ran(const json& report) {
  if (!report.contains("stages") || !report["stages"].contains("robustness")) return false;
  const json& s = report["stages"]["robustness"];
  const std::string status = s.is_object() && s.contains("status") && s["status"].is_string() ? s["status"].get<std::string>() : "";
  return status == "passed" || status == "failed";
}

std::string robustness_section(const json& stage, const CsvTable& envelope, const std::string& source,
                               const std::vector<XMarker>& markers) {
  auto get = [&](const json& parent, const char* key) -> const json& {
    if (!parent.contains(key)) throw std::runtime_error(source + ": stages.robustness." + key + ": required field is missing");
    return parent[key];
  };
  std::ostringstream h;
  h << "<h2>Robustness trials</h2>\n<p" << (get(stage, "status") == "passed" ? " class=\"ok\"" : " class=\"bad\"") << ">"
    << escape(get(stage, "verdict").get<std::string>()) << "</p>\n";
  const json& worst = get(stage, "worst_errors");
  h << "<p>Worst errors after the settle time (" << number(get(stage, "settle_time_s")) << " s): CoM "
    << number(get(worst, "com_m")) << " m, yaw " << number(get(worst, "yaw_rad")) << " rad, joints "
    << number(get(worst, "joint_rad")) << " rad. Failed trials (re-fly one with <code>amflat track SCENE --plan DIR "
       "--trial SEED</code>): ";
  const json& failed = get(stage, "failed_seeds");
  if (failed.empty()) h << "none";
  for (std::size_t i = 0; i < failed.size(); ++i) h << (i ? ", " : "") << failed[i].get<long>();
  h << ".</p>\n<table><tr><th>limit</th><th>worst usage</th><th>value</th><th>limit</th><th>t (s)</th><th>trial</th></tr>\n";
  for (const json& u : get(stage, "worst_usage")) {
    const double usage = u.value("usage", 0.0);
    h << "<tr" << (usage > 1.0 ? " class=\"bad\"" : "") << "><td>" << escape(u.value("name", "")) << "</td><td>"
      << number(json(100.0 * usage)) << " %</td><td>" << number(u.value("value", json(0.0))) << " " << escape(u.value("unit", ""))
      << "</td><td>" << number(u.value("limit", json(0.0))) << "</td><td>" << number(u.value("time_s", json(0.0)))
      << "</td><td>" << u.value("seed", 0) << "</td></tr>\n";
  }
  h << "</table>\n";
  Figure f;
  f.title = "errors over the trials (the largest at each instant)";
  f.columns = 1;
  f.panel_width = 1040.0;  // the page's width, as the two-column figures
  f.x_markers = markers;
  std::vector<double> t, com, yaw, joint;
  for (const auto& row : envelope.rows) {
    t.push_back(row[envelope.column("t")]);
    com.push_back(row[envelope.column("e_com_max")]);
    yaw.push_back(row[envelope.column("e_yaw_max")]);
    joint.push_back(row[envelope.column("e_q_max")]);
  }
  const json& tube = get(stage, "tube");
  f.panels.push_back({"CoM error envelope (per axis)", "t (s)", "m", {series("CoM", t, com)},
                      {{get(tube, "position_m").get<double>(), "tube", "", true}}, false});
  f.panels.push_back({"yaw and joint error envelopes", "t (s)", "rad", {series("yaw", t, yaw), series("joints", t, joint)},
                      {{get(tube, "angle_rad").get<double>(), "tube", "", true}}, false});
  h << inline_svg(render_svg(f)) << "\n";
  return h.str();
}

std::string time_label(double t) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "t = " << std::fixed << std::setprecision(2) << t << " s";
  return out.str();
}

// The base path, the tool path (with an arm) and the robot at 9 instants, labelled with their times.
std::string scene_views(const Scene& scene, const std::vector<TrajectorySample>& samples) {
  const Model model = make_model(scene);
  SceneViewOptions view;
  for (const TrajectorySample& s : samples) {
    const RigidBodyState x = rigid_body_state(s);
    view.base_path.push_back(s.p_WB);
    if (model.dof() > 0) view.tool_path.push_back(tool_point(model, {x.p_WB, x.R_WB, x.q}));
  }
  const int shown = 8;
  for (int i = 0; i <= shown; ++i) {
    const TrajectorySample& s = samples[(samples.size() - 1) * i / shown];
    const RigidBodyState x = rigid_body_state(s);
    view.robots.push_back({x.p_WB, x.R_WB, x.q});
    view.robot_labels.push_back(time_label(s.t));
  }
  view.robot_opacity = 0.45;
  return render_scene_svg(scene, view);
}

// Without a trajectory (a failed plan): the scene, its task points and, when the planner found
// them, the waypoints as faint robots on their path (waypoints.csv).
std::string waypoint_views(const Scene& scene, const std::string& waypoints_path) {
  SceneViewOptions view;
  if (present(waypoints_path)) {
    const CsvTable table = read_csv(waypoints_path);
    const int x = table.column("x"), y = table.column("y"), z = table.column("z"), yaw = table.column("yaw");
    std::vector<int> q;
    for (int j = 1; j <= scene.robot.dof(); ++j) q.push_back(table.column("q" + std::to_string(j)));
    for (const std::vector<double>& row : table.rows) {
      const Eigen::Vector3d p_WB(row[x], row[y], row[z]);
      Eigen::VectorXd angles(scene.robot.dof());
      for (int j = 0; j < scene.robot.dof(); ++j) angles[j] = row[q[static_cast<std::size_t>(j)]];
      view.base_path.push_back(p_WB);
      view.robots.push_back({p_WB, rotation_from_rpy(Eigen::Vector3d(0.0, 0.0, row[yaw])), angles});  // hovers: level
    }
  }
  view.robot_opacity = 0.35;
  return render_scene_svg(scene, view);
}

// One row per pipeline stage: its status and wall time (the collision stage's time is the
// refinement's in times_s).
std::string stages_table(const json& r) {
  const std::map<std::string, std::string> time_key = {{"waypoints", "waypoints"}, {"optimization", "optimization"},
                                                        {"collision", "refinement"}, {"audit", "audit"},
                                                        {"tracking", "tracking"}, {"robustness", "robustness"}};
  std::ostringstream h;
  h << "<h2>Stages</h2>\n<table><tr><th>stage</th><th>status</th><th>time (s)</th></tr>\n";
  for (const char* stage : {"hover", "waypoints", "optimization", "collision", "audit", "tracking", "robustness"}) {
    if (!r["stages"].contains(stage)) continue;
    const json& s = r["stages"][stage];
    const std::string status = s.value("status", "");
    const bool bad = status == "failed" || status == "too_close" || (std::string(stage) == "optimization" && !s.value("converged", true));
    const auto key = time_key.find(stage);
    h << "<tr" << (bad ? " class=\"bad\"" : "") << "><td>" << stage << "</td><td>" << escape(status) << "</td><td>"
      << (key != time_key.end() && r.contains("times_s") && r["times_s"].contains(key->second) && status != "not_run" &&
                  status != "skipped"
              ? number(r["times_s"][key->second])
              : "&#8212;")
      << "</td></tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string summary(const json& r) {
  std::ostringstream h;
  const bool feasible = r.value("feasible", false);
  h << "<p class=\"verdict " << (feasible ? "ok" : "bad") << "\">" << (feasible ? "Feasible" : "Infeasible");
  if (!feasible && r.contains("stage") && r["stage"].is_string())
    h << " (stage " << escape(r["stage"].get<std::string>()) << ")";
  h << "</p>\n";
  if (r.contains("failure") && r["failure"].is_string()) h << "<p>" << escape(r["failure"].get<std::string>()) << "</p>\n";
  if (r.contains("fallback") && r["fallback"].is_string())
    h << "<p>Fallback: " << escape(r["fallback"].get<std::string>()) << "</p>\n";
  h << "<table><tr><th>trajectory duration (s)</th><td>" << number(r["duration_s"]) << "</td></tr>\n";
  if (r.contains("times_s")) {
    h << "<tr><th>total time (s)</th><td>" << number(r["times_s"]["total"]) << "</td></tr>\n";
    // The stages' times are a fallback's own: the failed attempt's is the rest of the total.
    if (r["times_s"].contains("first_attempt") && r["times_s"]["first_attempt"].get<double>() > 0.0)
      h << "<tr><th>of which the failed motion-clearance attempt (s)</th><td>" << number(r["times_s"]["first_attempt"])
        << "</td></tr>\n";
  }
  if (r.contains("robot")) {
    const json& robot = r["robot"];
    h << "<tr><th>joints</th><td>" << robot.value("dof", 0) << "</td></tr>\n<tr><th>mass without payload (kg)</th><td>"
      << number(robot["total_mass_kg"]) << "</td></tr>\n<tr><th>hover thrust, heaviest payload (N)</th><td>"
      << number(robot["hover_thrust_max_payload_N"]) << " of " << number(robot["thrust_max_N"]) << "</td></tr>\n";
  }
  h << "</table>\n";
  if (r.contains("stages")) h << stages_table(r);
  if (r.contains("constraints")) {
    h << "<h2>Constraints</h2>\n<table><tr><th>constraint</th><th>worst</th><th>limit</th><th>margin</th>"
         "<th>usage</th><th>at t (s)</th></tr>\n";
    for (const json& c : r["constraints"]) {
      const bool violated = c["margin"].is_number() && c["margin"].get<double>() < 0.0;
      h << "<tr" << (violated ? " class=\"bad\"" : "") << "><td>" << escape(c.value("name", "")) << " ("
        << escape(c.value("unit", "")) << ")</td><td>" << number(c["worst"]) << "</td><td>" << number(c["limit"])
        << "</td><td>" << number(c["margin"]) << "</td><td>"
        << (c["usage"].is_number() ? number(100.0 * c["usage"].get<double>(), 3) + " %" : "&#8212;") << "</td><td>"
        << number(c["time_s"]) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (r.contains("findings") && !r["findings"].empty()) {
    h << "<h2>Findings</h2>\n<ul>\n";
    for (const json& f : r["findings"]) h << "<li>" << escape(f.get<std::string>()) << "</li>\n";
    h << "</ul>\n";
  }
  return h.str();
}

}  // namespace

std::string plan_report_html(const std::string& dir) {
  const std::string report_path = dir + "/report.json";
  const json report = read_json(report_path);
  ReportCheck(report, report_path).run();
  const std::string scene_file = report["scene"]["file"];
  Scene scene;
  try {
    scene = load_scene_file(scene_file);
  } catch (const SceneError& e) {
    throw std::runtime_error(report_path + ": scene.file: " + e.what());
  }
  // Every file the report says the plan wrote is read (and must read): a missing or damaged
  // one is an error, not a page without it. A verify report names its trajectory file.
  std::vector<TrajectorySample> samples;
  if (!report["duration_s"].is_null()) {
    const bool verified = report.value("mode", json()) == "verify" && report.value("trajectory_file", json()).is_string();
    const std::string trajectory = verified ? report["trajectory_file"].get<std::string>() : dir + "/trajectory.csv";
    if (!present(trajectory))
      throw std::runtime_error(trajectory + ": missing (" + report_path + " has a trajectory, duration_s " +
                               number(report["duration_s"]) + " s)");
    samples = read_trajectory_csv(trajectory, scene.robot.dof());
  }
  std::optional<CsvTable> tracking;
  if (tracking_ran(report)) {
    const std::string tracking_path = dir + "/tracking.csv";
    if (!present(tracking_path))
      throw std::runtime_error(tracking_path + ": missing (" + report_path + " has a tracking run, stages.tracking)");
    tracking = read_tracking_csv(tracking_path);
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
    << "<title>amflat plan: " << escape(scene.name) << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:2em;max-width:1150px}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}th{background:#f4f4f4}.verdict{font-size:1.4em;"
       "font-weight:bold}.ok{color:#1a7f37}.bad{color:#b42318}tr.bad td{background:#fde8e8}svg{max-width:100%;height:auto}"
       "</style>\n</head>\n<body>\n<h1>" << escape(scene.name) << "</h1>\n<p>Scene file " << escape(scene_file) << "</p>\n"
    << summary(report);
  const std::vector<XMarker> markers = payload_markers(samples);
  if (!samples.empty()) {
    const LimitSet limits(scene);
    const auto with_markers = [&](Figure f) {
      f.x_markers = markers;
      return inline_svg(render_svg(f));
    };
    h << "<h2>Scene, base path, tool path and robot</h2>\n" << inline_svg(scene_views(scene, samples)) << "\n"
      << "<h2>The motion in 3-D</h2>\n" << scene_3d_html(scene, samples) << "\n"
      << "<h2>Inputs and attitude</h2>\n" << with_markers(limits_figure(scene, limits, samples)) << "\n";
    if (scene.robot.dof() > 0) h << "<h2>Joint angles and rates</h2>\n" << with_markers(joints_figure(scene, limits, samples)) << "\n";
    h << "<h2>Clearance and tracking</h2>\n"
      << with_markers(clearance_figure(scene, samples, tracking ? &*tracking : nullptr, required_clearance(report))) << "\n";
  } else {
    const bool waypoints = present(dir + "/waypoints.csv");
    h << "<p>No trajectory was produced.</p>\n<h2>" << (waypoints ? "Scene, task points and waypoints" : "Scene and task points") << "</h2>\n"
      << "<p>" << (waypoints ? "The planner's waypoints (faint) on their path; the verdict above says where the plan stopped."
                             : "The planner found no waypoints; the verdict above says why.")
      << "</p>\n" << inline_svg(waypoint_views(scene, dir + "/waypoints.csv")) << "\n";
  }
  if (robustness_ran(report)) {
    const std::string path = dir + "/robustness.csv";
    if (!present(path))
      throw std::runtime_error(path + ": missing (" + report_path + " has robustness trials, stages.robustness)");
    h << robustness_section(report["stages"]["robustness"], read_csv(path), report_path, markers);
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace amflat
