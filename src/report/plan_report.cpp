#include "amflat/report/plan_report.hpp"
#include "amflat/report/robustness_report.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/model/model.hpp"
#include "amflat/report/tracking_report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

using json = nlohmann::ordered_json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json vector_json(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

json matrix_rows(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) rows.push_back(vector_json(m.row(r).transpose()));
  return rows;
}

json robot_json(const Scene& scene) {
  const Model model = make_model(scene);
  const ActuatorLimits& l = scene.robot.limits;
  json joints = json::array();
  for (const LinkDescription& link : scene.robot.arm.links)
    joints.push_back({{"q_min", link.limits.q_min}, {"q_max", link.limits.q_max}, {"dq_max", link.limits.dq_max},
                      {"tau_max", link.limits.tau_max}, {"ddq_max", number_or_null(link.limits.ddq_max)},
                      {"mass", link.mass}});
  json rotors = json::array();
  for (const RotorDescription& r : scene.robot.rotors)
    rotors.push_back({{"xyz_B", vector_json(r.xyz_B)}, {"spin", r.spin == RotorDescription::Spin::Cw ? "cw" : "ccw"},
                      {"thrust_min_N", r.thrust_min}, {"thrust_max_N", r.thrust_max},
                      {"torque_coefficient_m", r.torque_coefficient}});
  double max_payload = scene.task.payload;
  for (const TaskPoint& via : scene.task.via) max_payload = std::max(max_payload, via.payload.value_or(0.0));
  return {{"dof", scene.robot.dof()},
          {"base_mass_kg", scene.robot.base.mass},
          {"total_mass_kg", model.total_mass()},
          {"max_payload_kg", max_payload},
          // The thrust of a hover with the heaviest payload, against thrust_max below.
          {"hover_thrust_max_payload_N", (model.total_mass() + max_payload) * scene.gravity},
          // With rotors and no box in the scene, the boxes are the rotors' extents (outer bounds).
          {"thrust_min_N", l.thrust_min},
          {"thrust_max_N", l.thrust_max},
          {"thrust_box_given", l.thrust_given},
          {"tilt_max_rad", l.tilt_max},
          {"base_torque_max_Nm", vector_json(l.base_torque_max)},
          {"base_torque_box_given", l.base_torque_given},
          {"speed_max_m_s", number_or_null(l.speed_max)},
          {"body_rate_max_rad_s", {number_or_null(l.body_rate_roll_pitch_max), number_or_null(l.body_rate_yaw_max)}},
          {"rotors", rotors},
          {"joints", joints}};
}

json waypoints_json(const WaypointPlan& plan, double time) {
  json legs = json::array();
  for (const LegReport& leg : plan.legs)
    legs.push_back({{"leg", leg.leg}, {"solved", leg.solved}, {"status", leg.status}, {"time_s", leg.planning_time},
                    {"iterations", leg.iterations}, {"time_capped", leg.time_capped}, {"bridge_retry", leg.bridge_retry}, {"length", leg.length}, {"waypoints", leg.waypoints}, {"min_clearance_m", number_or_null(leg.min_clearance)}});
  return {{"status", plan.solved ? "solved" : "failed"},
          {"time_s", time},
          {"failure", plan.failure.empty() ? json(nullptr) : json(plan.failure)},
          {"required_clearance_m", plan.required_clearance},
          {"min_clearance_m", number_or_null(plan.min_clearance)},
          {"closest", plan.closest},
          {"legs", legs}};
}

json bound_json(const BoundViolation& v) {
  return {{"constraint", v.constraint}, {"value", v.value}, {"bound", v.bound}, {"time_s", v.time},
          {"excess", v.excess}, {"slack", v.slack}};
}

json optimization_json(const PlanResult& r, const PlanReportInfo& info) {
  const OptimizationResult& o = r.optimization;
  const OptimizerOptions& oo = info.options.optimizer;
  json violations = json::array();
  for (const BoundViolation& v : o.violations) violations.push_back(bound_json(v));
  return {{"status", o.status},
          {"solver", o.solver},
          {"converged", o.converged},
          {"iterations", r.optimization_iterations},
          {"final_solve", {{"iterations", o.iterations}, {"solves", o.solves}, {"collocation_points", o.collocation_points},
                           {"time_s", o.solve_time}, {"cost", o.cost}}},
          {"time_s", r.times.optimization},
          {"objective", oo.objective},
          {"time_weight", oo.objective == "time" ? json(nullptr) : json(oo.time_weight)},
          {"time_regularization", oo.objective == "time" ? json(oo.time_regularization) : json(nullptr)},
          {"stretch", o.stretch},
          {"actuator_reserve", oo.reserves.actuator},
          {"tilt_reserve", oo.reserves.tilt},
          {"joint_rate_reserve", oo.reserves.joint_rate},
          {"segments", o.trajectory ? o.trajectory->com().segments() : 0},
          {"tightest", bound_json(o.tightest)},
          {"fine_check_dt_s", oo.check_dt},
          {"violations", violations}};
}

json collision_json(const PlanResult& r, const PlanReportInfo& info) {
  json rounds = json::array();
  for (const CollisionRound& c : r.collision_rounds)
    rounds.push_back({{"min_clearance_m", number_or_null(c.min_clearance)}, {"time_s", c.time}, {"closest", c.closest},
                      {"segments_too_close", c.segments}, {"knots_added", c.knots_added}});
  const bool clean = !r.collision_rounds.empty() && r.collision_rounds.back().segments.empty();
  return {{"status", clean ? "clear" : "too_close"},
          {"time_s", r.times.refinement},
          {"check_dt_s", info.options.collision_dt},
          {"refinement_rounds", r.collision_rounds.empty() ? 0 : static_cast<int>(r.collision_rounds.size()) - 1},
          {"rounds", rounds}};
}

json audit_json(const TrajectoryAudit& a, double time, const PlanReportInfo& info) {
  return {{"status", a.within_limits && a.collision_free && a.consistent ? "passed" : "failed"},
          {"within_limits", a.within_limits},
          {"collision_free", a.collision_free},
          {"consistent", a.consistent},
          {"time_s", time},
          {"sample_dt_s", info.mode == "plan" ? json(info.options.audit_dt) : json(nullptr)},
          {"binding_constraint", a.binding_constraint},
          {"dynamics", {{"max_relative_residual", a.dynamics.max_relative_residual},
                        {"residual_time_s", a.dynamics.time},
                        {"max_velocity_mismatch", a.dynamics.max_velocity_mismatch},
                        {"max_acceleration_mismatch", a.dynamics.max_acceleration_mismatch}}},
          {"rotor_columns", a.rotor_columns.present
                                ? json{{"max_relative_mismatch", a.rotor_columns.max_relative_mismatch},
                                       {"mismatch_time_s", a.rotor_columns.mismatch_time},
                                       {"outside_samples", a.rotor_columns.outside_samples}}
                                : json(nullptr)}};
}

json constraints_json(const TrajectoryAudit& a) {
  json list = json::array();
  for (const ConstraintMargin& c : a.constraints)
    list.push_back({{"name", c.name}, {"unit", c.unit}, {"worst", number_or_null(c.worst)}, {"limit", number_or_null(c.limit)},
                    {"margin", number_or_null(c.margin)}, {"usage", number_or_null(c.usage)}, {"time_s", c.time}});
  return list;
}

}  // namespace

void write_waypoints_csv(const std::string& path, const WaypointPlan& plan, int dof) {
  std::vector<std::string> header = {"leg", "x", "y", "z", "yaw"};
  for (int j = 1; j <= dof; ++j) header.push_back("q" + std::to_string(j));
  CsvWriter out(path, header);
  for (const Waypoint& w : plan.waypoints) {
    std::vector<double> row = {static_cast<double>(w.leg), w.p_WB.x(), w.p_WB.y(), w.p_WB.z(), w.yaw};
    row.insert(row.end(), w.q.data(), w.q.data() + w.q.size());
    out.write_row(row);
  }
  out.commit();
}

std::string polynomials_json(const Scene& scene, const PolynomialFlatTrajectory& trajectory,
                             const std::vector<TrajectoryKnot>& knots) {
  json j;
  j["schema"] = "amflat.polynomials";
  j["version"] = 1;
  j["scene"] = scene.name;
  j["basis"] = "per segment s and channel: p(t) = sum_n a_n u^n, u = (t - t_s) / T_s in [0, 1]";
  json com_channels = {"cx", "cy", "cz"}, angle_channels = {"yaw"};
  for (int i = 1; i <= scene.robot.dof(); ++i) angle_channels.push_back("q" + std::to_string(i));
  j["channels"] = {{"com", com_channels}, {"angles", angle_channels}};
  j["units"] = {{"com", "m"}, {"angles", "rad"}, {"time", "s"}, {"payload", "kg"}};
  const PiecewisePolynomial &com = trajectory.com(), &angles = trajectory.angles();
  j["degree"] = {{"com", com.degree()}, {"angles", angles.degree()}};
  j["knot_times_s"] = com.knots();
  json knot_list = json::array();
  for (const TrajectoryKnot& k : knots)
    knot_list.push_back({{"leg", k.leg}, {"rest", k.rest}, {"exact", k.exact}, {"payload_kg", k.payload},
                         {"reference", {{"x", k.p_WB.x()}, {"y", k.p_WB.y()}, {"z", k.p_WB.z()}, {"yaw", k.yaw},
                                        {"q", vector_json(k.q)}}}});
  j["knots"] = knot_list;
  json segments = json::array();
  for (int s = 0; s < com.segments(); ++s)
    segments.push_back({{"t0_s", com.knots()[s]}, {"duration_s", com.durations()[s]}, {"leg", knots[s].leg},
                        {"payload_kg", trajectory.payload_at(com.knots()[s])},
                        {"com", matrix_rows(com.coefficients(s))}, {"angles", matrix_rows(angles.coefficients(s))}});
  j["segments"] = segments;
  return j.dump(2) + "\n";
}

namespace {

// The whole file, or a named error (a directory, unreadable, binary, larger than the cap).
std::string read_whole_file(const std::string& path) {
  try {
    return read_text_file(path, kMaxJsonBytes, "JSON file");
  } catch (const FileReadError& e) {
    throw std::invalid_argument(e.what());
  }
}

// A finite number at j[key], or a named error.
double finite_number(const json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key)) throw std::invalid_argument(where + "." + key + ": missing");
  if (!j[key].is_number()) throw std::invalid_argument(where + "." + key + ": not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw std::invalid_argument(where + "." + key + ": not finite");
  return v;
}

Eigen::MatrixXd coefficient_rows(const json& j, const std::string& where, int rows, int columns) {
  if (!j.is_array() || static_cast<int>(j.size()) != rows)
    throw std::invalid_argument(where + ": needs " + std::to_string(rows) + " rows (one per channel)");
  Eigen::MatrixXd m(rows, columns);
  for (int r = 0; r < rows; ++r) {
    const json& row = j[static_cast<std::size_t>(r)];
    const std::string at = where + "[" + std::to_string(r) + "]";
    if (!row.is_array() || static_cast<int>(row.size()) != columns)
      throw std::invalid_argument(at + ": needs " + std::to_string(columns) + " coefficients (degree + 1)");
    for (int c = 0; c < columns; ++c) {
      const json& v = row[static_cast<std::size_t>(c)];
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw std::invalid_argument(at + "[" + std::to_string(c) + "]: not a finite number");
      m(r, c) = v.get<double>();
    }
  }
  return m;
}

}  // namespace

PolynomialFlatTrajectory read_polynomials_json(const std::string& path, int dof) {
  const std::string text = read_whole_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(path + ": not JSON (" + e.what() + ")");
  }
  auto fail = [&](const std::string& what) { return std::invalid_argument(path + ": " + what); };
  if (!j.is_object() || j.value("schema", "") != "amflat.polynomials")
    throw fail("schema: not an amflat.polynomials file (plan writes it as DIR/polynomials.json)");
  if (!j.contains("version") || j["version"] != 1) throw fail("version: only version 1 is read");
  const json& channels = j.contains("channels") ? j["channels"] : json();
  if (!channels.is_object() || !channels.contains("angles") || !channels["angles"].is_array() ||
      static_cast<int>(channels["angles"].size()) != 1 + dof)
    throw fail("channels.angles: needs yaw and q1..q" + std::to_string(dof) + " (" + std::to_string(1 + dof) +
               " channels) for this scene's robot");
  if (!channels.contains("com") || !channels["com"].is_array() || channels["com"].size() != 3)
    throw fail("channels.com: needs cx, cy, cz");
  const json& degree = j.contains("degree") ? j["degree"] : json();
  int degrees[2] = {0, 0};
  const char* names[2] = {"com", "angles"};
  for (int i = 0; i < 2; ++i) {
    if (!degree.is_object() || !degree.contains(names[i]) || !degree[names[i]].is_number_integer())
      throw fail(std::string("degree.") + names[i] + ": missing or not a whole number");
    degrees[i] = degree[names[i]].get<int>();
    if (degrees[i] < 0 || degrees[i] > 40) throw fail(std::string("degree.") + names[i] + ": must be in [0, 40]");
  }
  if (!j.contains("segments") || !j["segments"].is_array() || j["segments"].empty())
    throw fail("segments: missing or empty");
  const json& segments = j["segments"];
  std::vector<double> durations, payloads;
  std::vector<Eigen::MatrixXd> com, angles;
  double t0 = 0.0;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const std::string where = path + ": segments[" + std::to_string(s) + "]";
    const json& seg = segments[s];
    if (!seg.is_object()) throw std::invalid_argument(where + ": not an object");
    const double start = finite_number(seg, "t0_s", where), T = finite_number(seg, "duration_s", where);
    const double payload = finite_number(seg, "payload_kg", where);
    if (!(T > 0.0)) throw std::invalid_argument(where + ".duration_s: must be positive");
    if (payload < 0.0) throw std::invalid_argument(where + ".payload_kg: must not be negative");
    if (s == 0) t0 = start;
    const double expected = t0 + std::accumulate(durations.begin(), durations.end(), 0.0);
    if (std::abs(start - expected) > 1e-9 * (1.0 + std::abs(expected)))
      throw std::invalid_argument(where + ".t0_s: " + format_double(start) + " s, but the segments before end at " +
                                  format_double(expected) + " s");
    if (!seg.contains("com") || !seg.contains("angles")) throw std::invalid_argument(where + ": needs com and angles");
    com.push_back(coefficient_rows(seg["com"], where + ".com", 3, degrees[0] + 1));
    angles.push_back(coefficient_rows(seg["angles"], where + ".angles", 1 + dof, degrees[1] + 1));
    durations.push_back(T);
    payloads.push_back(payload);
  }
  payloads.push_back(payloads.back());  // the last knot keeps the last segment's payload
  return PolynomialFlatTrajectory(PiecewisePolynomial(t0, durations, com), PiecewisePolynomial(t0, durations, angles),
                                  payloads);
}

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::uint64_t h = 1469598103934665603ULL;
  for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) {
    h ^= static_cast<unsigned char>(*it);
    h *= 1099511628211ULL;
  }
  std::ostringstream out;
  out << std::hex << std::setw(16) << std::setfill('0') << h;
  return out.str();
}

namespace {

// A path as report.json keeps it: absolute, so that the report reads from any working folder
// (as given when the working folder is gone).
std::string absolute_path(const std::string& path) {
  std::error_code error;
  const std::filesystem::path absolute = std::filesystem::absolute(path, error);
  return error ? path : absolute.string();
}

}  // namespace

std::string plan_report_json(const PlanReportInfo& info, const Scene& scene, const PlanResult& r) {
  const std::string scene_file = info.scene_file.empty() ? "" : absolute_path(info.scene_file);
  json j;
  j["schema"] = "amflat.plan";
  j["version"] = 1;
  j["mode"] = info.mode;
  j["scene"] = {{"name", scene.name}, {"file", scene_file},
                {"fnv1a64", scene_file.empty() ? json(nullptr) : json(file_hash(scene_file))}};
  if (!info.trajectory_file.empty()) j["trajectory_file"] = absolute_path(info.trajectory_file);
  j["robot"] = robot_json(scene);
  j["feasible"] = r.feasible;
  j["stage"] = r.stage.empty() ? json(nullptr) : json(r.stage);
  j["failure"] = r.failure.empty() ? json(nullptr) : json(r.failure);
  j["fallback"] = r.fallback.empty() ? json(nullptr) : json(r.fallback);
  j["duration_s"] = r.samples.empty() ? json(nullptr) : json(r.samples.back().t - r.samples.front().t);
  j["times_s"] = {{"waypoints", r.times.waypoints}, {"optimization", r.times.optimization},
                  {"refinement", r.times.refinement}, {"audit", r.times.audit}, {"tracking", r.times.tracking},
                  {"robustness", r.times.robustness}, {"total", r.times.total},
                  {"first_attempt", r.times.first_attempt}};
  // Every stage of the mode is listed; one that did not run says why: an earlier stage decided
  // the verdict ("not_run"), or it was switched off ("skipped": tracking with --no-track).
  const json not_run = {{"status", "not_run"}};
  json stages;
  if (info.mode == "plan") {
    stages["hover"] = {{"status", r.hover_checked ? "passed" : "failed"},
                       {"failure", r.hover_checked ? json(nullptr) : json(r.failure)}};
    stages["waypoints"] = r.hover_checked ? waypoints_json(r.waypoints, r.times.waypoints) : not_run;
    const bool optimized = r.waypoints.solved && !r.knots.empty();
    stages["optimization"] = optimized ? optimization_json(r, info) : not_run;
    stages["collision"] = optimized && !r.collision_rounds.empty() ? collision_json(r, info) : not_run;
  }
  stages["audit"] = r.audit ? audit_json(*r.audit, r.times.audit, info) : not_run;
  if (r.tracking) {
    TrackingRunInfo tracking_info{scene.name, scene_file, "the optimized trajectory", info.options.controller,
                                  info.options.closed_loop, {}};
    json t = json::parse(tracking_json(tracking_info, make_model(scene), r.tracking->summary));
    t["status"] = r.tracking->summary.feasible ? "passed" : "failed";
    t["time_s"] = r.times.tracking;
    stages["tracking"] = t;
  } else if (info.mode == "plan") {
    stages["tracking"] = {{"status", info.options.track ? "not_run" : "skipped"}};
  }
  if (r.robustness && r.robustness->status != "skipped") {
    stages["robustness"] = json::parse(robustness_json(*r.robustness));
  } else if (info.mode == "plan") {
    const bool off = !info.options.track || info.options.robustness.trials == 0;
    stages["robustness"] = {{"status", off ? "skipped" : "not_run"}};
  }
  j["stages"] = stages;
  if (r.audit) {
    const TrajectoryAudit& a = *r.audit;
    j["constraints"] = constraints_json(a);
    j["singularity"] = {{"min_thrust_N", a.min_thrust},
                        {"max_abs_roll_rad", a.max_abs_roll},
                        {"max_abs_pitch_rad", a.max_abs_pitch},
                        {"roll_margin_rad", M_PI_2 - a.max_abs_roll},
                        {"pitch_margin_rad", M_PI_2 - a.max_abs_pitch}};
    json clearance = nullptr;
    for (const ConstraintMargin& c : a.constraints)
      if (c.name == "clearance")
        clearance = {{"min_m", c.worst}, {"required_m", c.limit}, {"time_s", c.time}, {"closest", a.closest}};
    j["clearance"] = clearance;
  }
  std::vector<std::string> findings;
  // The failure first; it is often one of the stages' own findings, listed once.
  auto add = [&](const std::string& f) {
    if (std::find(findings.begin(), findings.end(), f) == findings.end()) findings.push_back(f);
  };
  if (!r.failure.empty()) add(r.failure);
  if (r.audit)
    for (const std::string& f : r.audit->findings) add(f);
  if (r.tracking)
    for (const std::string& f : r.tracking->summary.findings) add(f);
  if (r.robustness && r.robustness->status != "skipped") add("robustness: " + r.robustness->verdict);
  j["findings"] = findings;
  return j.dump(2) + "\n";
}

PlanResult verification_result(TrajectoryAudit audit, std::vector<TrajectorySample> samples, double seconds) {
  PlanResult result;
  result.audit = std::move(audit);
  result.samples = std::move(samples);
  result.times.audit = result.times.total = seconds;
  const TrajectoryAudit& a = *result.audit;
  result.feasible = a.within_limits && a.collision_free && a.consistent;
  if (!result.feasible) {
    result.stage = "audit";
    result.failure = a.findings.empty() ? "the audit failed" : a.findings.front();
  }
  return result;
}

}  // namespace amflat
