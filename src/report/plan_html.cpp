#include "amflat/report/plan_html.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/report/scene_view.hpp"
#include "amflat/report/svg_plot.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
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

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not a JSON report (" + std::string(e.what()) + ")");
  }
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

Figure limits_figure(const Scene& scene, const std::vector<TrajectorySample>& samples) {
  const int k = scene.robot.dof();
  std::vector<double> t, thrust, roll, pitch;
  std::vector<std::vector<double>> tau_B(3), tau(k), q(k);
  for (const TrajectorySample& s : samples) {
    t.push_back(s.t);
    thrust.push_back(s.thrust);
    roll.push_back(s.rpy[0]);
    pitch.push_back(s.rpy[1]);
    for (int a = 0; a < 3; ++a) tau_B[a].push_back(s.tau_B[a]);
    for (int j = 0; j < k; ++j) tau[j].push_back(s.tau_joints[j]), q[j].push_back(s.q[j]);
  }
  const ActuatorLimits& l = scene.robot.limits;
  Figure f;
  f.title = scene.name + ": inputs and attitude against their limits";
  f.columns = 2;
  f.panels.push_back({"thrust", "t (s)", "N", {series("T", t, thrust)},
                      {{l.thrust_min, "thrust_min", "", true}, {l.thrust_max, "thrust_max", "", true}}, false});
  f.panels.push_back({"tilt", "t (s)", "rad", {series("roll", t, roll), series("pitch", t, pitch)},
                      symmetric(l.tilt_max, "tilt_max"), false});
  const char* axes[3] = {"tau_x", "tau_y", "tau_z"};
  for (int a = 0; a < 3; ++a)
    f.panels.push_back({std::string("base torque ") + axes[a], "t (s)", "N m", {series(axes[a], t, tau_B[a])},
                        symmetric(l.base_torque_max[a], "limit"), false});
  for (int j = 0; j < k; ++j) {
    const JointLimits& jl = scene.robot.arm.links[j].limits;
    const std::string name = std::to_string(j + 1);
    f.panels.push_back({"joint " + name + " torque", "t (s)", "N m", {series("tau" + name, t, tau[j])},
                        symmetric(jl.tau_max, "limit"), false});
    f.panels.push_back({"joint " + name + " angle", "t (s)", "rad", {series("q" + name, t, q[j])},
                        {{jl.q_min, "q_min", "", true}, {jl.q_max, "q_max", "", true}}, false});
  }
  return f;
}

Figure clearance_figure(const Scene& scene, const std::vector<TrajectorySample>& samples, const std::string& tracking_csv) {
  Figure f;
  f.title = scene.name + ": clearance and tracking";
  f.columns = 2;
  if (!scene.world.obstacles.empty()) {
    CollisionChecker checker(scene);
    std::vector<double> t, d;
    for (const TrajectorySample& s : samples) {
      const RigidBodyState x = rigid_body_state(s);
      t.push_back(s.t);
      d.push_back(std::max(0.0, checker.obstacle_separation({x.p_WB, x.R_WB, x.q})));
    }
    f.panels.push_back({"clearance to the obstacles", "t (s)", "m", {series("distance", t, d)},
                        {{scene.world.clearance, "required", "", true}}, false});
  }
  if (!tracking_csv.empty()) {
    const CsvTable table = read_csv(tracking_csv);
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

std::string scene_views(const Scene& scene, const std::vector<TrajectorySample>& samples) {
  SceneViewOptions view;
  for (const TrajectorySample& s : samples) view.base_path.push_back(s.p_WB);
  const int shown = 8;
  for (int i = 0; i <= shown; ++i) {
    const TrajectorySample& s = samples[(samples.size() - 1) * i / shown];
    const RigidBodyState x = rigid_body_state(s);
    view.robots.push_back({x.p_WB, x.R_WB, x.q});
  }
  view.robot_opacity = 0.45;
  return render_scene_svg(scene, view);
}

// One row per pipeline stage: its status and wall time (the collision stage's time is the
// refinement's in times_s).
std::string stages_table(const json& r) {
  const std::map<std::string, std::string> time_key = {{"waypoints", "waypoints"}, {"optimization", "optimization"},
                                                        {"collision", "refinement"}, {"audit", "audit"},
                                                        {"tracking", "tracking"}};
  std::ostringstream h;
  h << "<h2>Stages</h2>\n<table><tr><th>stage</th><th>status</th><th>time (s)</th></tr>\n";
  for (const char* stage : {"hover", "waypoints", "optimization", "collision", "audit", "tracking"}) {
    if (!r["stages"].contains(stage)) continue;
    const json& s = r["stages"][stage];
    const std::string status = s.value("status", "");
    const bool bad = status == "failed" || status == "too_close" || (std::string(stage) == "optimization" && !s.value("converged", true));
    const auto key = time_key.find(stage);
    h << "<tr" << (bad ? " class=\"bad\"" : "") << "><td>" << stage << "</td><td>" << escape(status) << "</td><td>"
      << (key != time_key.end() && r.contains("times_s") && status != "not_run" && status != "skipped"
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
  h << "<table><tr><th>trajectory duration (s)</th><td>" << number(r["duration_s"]) << "</td></tr>\n";
  if (r.contains("times_s")) h << "<tr><th>total time (s)</th><td>" << number(r["times_s"]["total"]) << "</td></tr>\n";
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
  const json report = read_json(dir + "/report.json");
  const std::string scene_file = report.contains("scene") ? report["scene"].value("file", "") : "";
  if (scene_file.empty()) throw std::runtime_error(dir + "/report.json: names no scene file");
  const Scene scene = load_scene_file(scene_file);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
    << "<title>amflat plan: " << escape(scene.name) << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:2em;max-width:1150px}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}th{background:#f4f4f4}.verdict{font-size:1.4em;"
       "font-weight:bold}.ok{color:#1a7f37}.bad{color:#b42318}tr.bad td{background:#fde8e8}svg{max-width:100%;height:auto}"
       "</style>\n</head>\n<body>\n<h1>" << escape(scene.name) << "</h1>\n<p>Scene file " << escape(scene_file) << "</p>\n"
    << summary(report);
  std::ifstream trajectory(dir + "/trajectory.csv");
  if (trajectory.good()) {
    const std::vector<TrajectorySample> samples = read_trajectory_csv(dir + "/trajectory.csv", scene.robot.dof());
    const std::string tracking = std::ifstream(dir + "/tracking.csv").good() ? dir + "/tracking.csv" : "";
    h << "<h2>Scene, base path and robot</h2>\n" << inline_svg(scene_views(scene, samples)) << "\n"
      << "<h2>Inputs and attitude</h2>\n" << inline_svg(render_svg(limits_figure(scene, samples))) << "\n"
      << "<h2>Clearance and tracking</h2>\n" << inline_svg(render_svg(clearance_figure(scene, samples, tracking))) << "\n";
  } else {
    h << "<p>No trajectory was produced.</p>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace amflat
