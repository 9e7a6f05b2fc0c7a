// One limit set, one name per limit, in every stage: a violated limit is named by the hover
// check, check-scene, the planner's verdict, the optimizer, the audit (and `amflat verify`),
// the closed-loop summary, the simulate/flatmap warnings, report.json and `amflat batch`
// with the LimitSet's own spelling (to_string(LimitId)); every name a stage reports is one of
// LimitSet(scene).limits() (or a clearance, a stage, the controller's thrust_ddot). Walked
// with tau2 (joint 2 torque) on the paper's scene, the total tilt, and rotor1_max on the quad
// X. Then the rotor columns of the trajectory file against an independent allocation matrix,
// and rotors in the closed loop: commands beyond them clipped per rotor and counted, and the
// plant's applied wrench always reachable.
#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/limits/limit_set.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotor_actuation.hpp"
#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/closed_loop.hpp"
#include "amflat/verification/trajectory_audit.hpp"
#include "cli_helpers.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace amflat {
namespace {

using namespace amflat::testing;
namespace fs = std::filesystem;
using json = nlohmann::json;

// ------------------------------------------------------------------ scenes as text

std::string shipped_text(const std::string& name) { return read_text(scene(name)); }

// `text` with the n-th (1-based) occurrence of `from` replaced; the occurrence must exist.
std::string replace_nth(std::string text, const std::string& from, const std::string& to, int n = 1) {
  std::size_t at = std::string::npos;
  for (int i = 0; i < n; ++i) {
    at = text.find(from, at == std::string::npos ? 0 : at + from.size());
    if (at == std::string::npos) break;
  }
  EXPECT_NE(at, std::string::npos) << "occurrence " << n << " of '" << from << "'";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

int occurrences(const std::string& text, const std::string& word) {
  int n = 0;
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

// The paper's scene with joint 2's torque limit (6 N m, the second `tau: 6.0` of the file:
// link 1 first, then link 2) set to `tau`, and its `expect` line replaced.
std::string paper_with_joint2_torque(const std::string& tau, const std::string& expect = "expect: feasible") {
  std::string text = shipped_text("paper_delivery.yaml");
  EXPECT_EQ(occurrences(text, "tau: 6.0"), 2) << "the scene's joint limits changed";
  text = replace_nth(text, "tau: 6.0", "tau: " + tau, 2);
  return replace_nth(text, "expect: feasible", expect);
}

std::string paper_with_tilt_max(const std::string& tilt, const std::string& expect = "expect: feasible") {
  std::string text = replace_nth(shipped_text("paper_delivery.yaml"), "tilt_max: 0.6", "tilt_max: " + tilt);
  return replace_nth(text, "expect: feasible", expect);
}

// A fresh folder for one test's files.
std::string folder(const std::string& name) {
  const std::string dir = temp("limit_stages_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string write_scene(const std::string& dir, const std::string& file, const std::string& text) {
  const std::string path = dir + "/" + file;
  write_text(path, text);
  return path;
}

// ------------------------------------------------------------------ names

std::set<std::string> limit_names(const LimitSet& set) {
  std::set<std::string> names;
  for (const Limit& l : set.limits()) names.insert(l.name);
  return names;
}

// `word` in `text` as a whole name (not inside a longer one: tau2 is not in tau20 or dtau2).
bool names_whole(const std::string& text, const std::string& word) {
  auto name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1))
    if ((at == 0 || !name_char(text[at - 1])) && (at + word.size() == text.size() || !name_char(text[at + word.size()])))
      return true;
  return false;
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

// The limit names a closed-loop finding starts with: "NAME: label reaches ..." (tilt, rates,
// joints) or "NAME reaches 100% of its limit ..." (inputs); "" for the other findings.
std::string finding_name(const std::string& finding) {
  static const std::regex colon("^([a-z][a-z0-9_]*): "), peak("^([a-z][a-z0-9_]*) reaches [0-9]+% of its limit");
  std::smatch m;
  if (std::regex_search(finding, m, colon) || std::regex_search(finding, m, peak)) return m[1];
  return "";
}

// The names in "warning: t = T s: NAME: ..." lines, with their times as printed.
std::vector<std::pair<std::string, std::string>> warning_names(const std::string& output) {
  static const std::regex line("warning: t = ([^ ]+) s: ([a-z][a-z0-9_]*): ");
  std::vector<std::pair<std::string, std::string>> out;
  for (auto it = std::sregex_iterator(output.begin(), output.end(), line); it != std::sregex_iterator(); ++it)
    out.emplace_back((*it)[2], (*it)[1]);
  return out;
}

// Every name a closed-loop summary reports is the model's LimitSet's (or the controller's own
// thrust_ddot bound, which is no limit of the robot).
void expect_summary_names_known(const TrackingSummary& s, const std::set<std::string>& known) {
  for (const InputPeak& p : s.peaks)
    EXPECT_TRUE(known.count(p.name) || p.name == "thrust_ddot") << "peak " << p.name;
  for (const std::string& f : s.findings) {
    const std::string name = finding_name(f);
    EXPECT_TRUE(name.empty() || known.count(name) || name == "thrust_ddot") << f;
  }
}

const InputPeak* peak_named(const TrackingSummary& s, const std::string& name) {
  for (const InputPeak& p : s.peaks)
    if (p.name == name) return &p;
  return nullptr;
}

const ConstraintMargin* margin_named(const TrajectoryAudit& a, const std::string& name) {
  for (const ConstraintMargin& c : a.constraints)
    if (c.name == name) return &c;
  return nullptr;
}

bool any_starts_with(const std::vector<std::string>& sentences, const std::string& prefix) {
  return std::any_of(sentences.begin(), sentences.end(), [&](const std::string& s) { return starts_with(s, prefix); });
}

std::string joined(const std::vector<std::string>& sentences) {
  std::string all;
  for (const std::string& s : sentences) all += s + "\n";
  return all;
}

// Per-sample checks counted, so that a broken property reports once (how many samples, and
// the first) instead of once per sample.
struct Tally {
  int checked = 0, failed = 0;
  std::string first;
  void check(bool ok, const std::string& what) {
    ++checked;
    if (ok) return;
    if (failed++ == 0) first = what;
  }
};
#define EXPECT_ALL(tally) \
  EXPECT_EQ((tally).failed, 0) << #tally ": " << (tally).failed << " of " << (tally).checked << " fail, first: " << (tally).first

std::string sci(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.3g", v);
  return s;
}

std::string str(const Eigen::Vector4d& w) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << w[0] << ", " << w[1] << ", " << w[2] << ", " << w[3] << ")";
  return s.str();
}

// ------------------------------------------------------------------ runs

PlanResult plan_without_tracking(const Scene& scene) {
  PlanOptions o;
  o.track = false;
  return plan_trajectory(scene, o);
}

// `amflat plan SCENE --out DIR --no-track`; DIR/trajectory.csv read for the scene's joints.
std::vector<TrajectorySample> plan_file(const std::string& scene_path, const std::string& dir, int dof) {
  const CommandResult r = run_amflat("plan " + scene_path + " --out " + dir + " --no-track");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_trajectory_csv(dir + "/trajectory.csv", dof);
}

// The flat trajectory sampled every dt from its start to its end (a whole number of dt).
std::vector<FlatOutputSample> sample_flat(const FlatTrajectory& trajectory, double dt) {
  const long n = std::lround((trajectory.end_time() - trajectory.start_time()) / dt);
  std::vector<FlatOutputSample> out;
  for (long i = 0; i <= n; ++i) {
    const double t = trajectory.start_time() + static_cast<double>(i) * dt;
    out.push_back({t, trajectory.at(t), trajectory.payload_at(t)});
  }
  return out;
}

// `amflat batch FOLDER --check-expect --no-track` on a folder of scenes.
CommandResult batch(const std::string& scenes, const std::string& out) {
  fs::remove_all(out);
  return run_amflat("batch " + scenes + " --out " + out + " --check-expect --no-track --jobs 2");
}

// The number after `after` in `text` (e.g. "needs 1.22 N m" -> 1.22); NaN when absent.
double number_after(const std::string& text, const std::string& after) {
  const std::size_t at = text.find(after);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + after.size(), nullptr);
}

// =================================================================== 1. one name per limit

// tau2 (joint 2 torque) lowered from 6 to 1 N m on the paper's scene: the hover at the
// pick-up needs about 1.22 N m. Guards against any stage naming the limit differently
// ("joint2_torque", "tau_2", "tau[1]", a label instead of the name), against a stage missing
// the violation, and against names outside the LimitSet.
TEST(LimitStages, Joint2TorqueIsNamedTau2ByEveryStage) {
  const std::string dir = folder("tau2");
  const std::string weak_text = paper_with_joint2_torque("1.0", "expect: {verdict: infeasible, constraint: tau2}");
  const std::string weak_path = write_scene(dir, "weak_tau2.yaml", weak_text);
  const Scene weak = parse_scene(weak_text, weak_path);
  const Scene paper = load_scene_file(scene("paper_delivery.yaml"));

  // The set's own spelling and the limit itself.
  const std::string name = to_string(LimitId{LimitKind::JointTorque, 1});
  ASSERT_EQ(name, "tau2");
  const LimitSet set(weak, LimitReserves{0.0, 0.0, 0.0});
  const std::set<std::string> known = limit_names(set);
  const int at = set.find({LimitKind::JointTorque, 1});
  ASSERT_GE(at, 0);
  EXPECT_EQ(set.limits()[at].name, name);
  EXPECT_DOUBLE_EQ(set.limits()[at].limit, 1.0);
  EXPECT_EQ(set.limits()[at].label, "joint 2 torque");
  EXPECT_TRUE(known.count("tau1") && !known.count("tau3"));

  // Hover check: every failing hover is tau2's, and needs what the static hover needs.
  const std::vector<std::string> hover = hover_failures(weak, LimitReserves{0.0, 0.0, 0.0}, HoverPoints::EveryTaskPoint);
  ASSERT_FALSE(hover.empty());
  for (const std::string& f : hover) EXPECT_TRUE(starts_with(f, "tau2: hovering at ")) << f;
  ASSERT_TRUE(starts_with(hover.front(), "tau2: hovering at task.via[0] (payload 0.5 kg) needs ")) << hover.front();
  {
    Model model = make_model(weak);
    set_payload_mass(model, 0.5);
    const double need = std::abs(static_hover_input(model, weak.task.via[0].q).tau_joints[1]);
    EXPECT_GT(need, 1.0);
    EXPECT_NEAR(number_after(hover.front(), "needs "), need, 1e-3 * need) << hover.front();
  }
  const std::vector<std::string> reserved = hover_failures(weak, OptimizerOptions{}.reserves);
  ASSERT_FALSE(reserved.empty());
  for (const std::string& f : reserved) EXPECT_TRUE(starts_with(f, "tau2: ")) << f;
  EXPECT_NE(reserved.front().find("actuator reserve"), std::string::npos) << reserved.front();
  EXPECT_TRUE(hover_failures(paper, LimitReserves{0.0, 0.0, 0.0}, HoverPoints::EveryTaskPoint).empty());

  // The planner stops at that stage, naming it.
  const PlanResult stopped = plan_without_tracking(weak);
  EXPECT_FALSE(stopped.feasible);
  EXPECT_EQ(stopped.stage, "hover");
  EXPECT_EQ(stopped.failure, reserved.front());

  // check-scene prints every failing hover and exits 1.
  const CommandResult check = run_amflat("check-scene " + weak_path);
  EXPECT_EQ(check.exit_code, 1) << check.output;
  EXPECT_NE(check.output.find("infeasible    " + hover.front()), std::string::npos) << check.output;

  // amflat plan: report.json's verdict names it.
  const CommandResult plan = run_amflat("plan " + weak_path + " --out " + dir + "/weak_plan --no-track");
  EXPECT_EQ(plan.exit_code, 1) << plan.output;
  const json report = json::parse(read_text(dir + "/weak_plan/report.json"));
  EXPECT_EQ(report["stage"], "hover");
  EXPECT_TRUE(starts_with(report["failure"].get<std::string>(), "tau2: ")) << report["failure"];

  // The optimizer on the original plan's knots, held to the weak limit: the rest at the
  // pick-up cannot be held within 0.9 N m (the reserved bound), and the fine check says so.
  const PlanResult original = plan_without_tracking(paper);
  ASSERT_TRUE(original.feasible) << original.failure;
  OptimizerOptions quick;
  quick.max_refinements = 0;
  quick.max_iterations = 200;
  const OptimizationResult opt = optimize_trajectory(weak, original.knots, quick);
  EXPECT_FALSE(opt.converged);
  ASSERT_FALSE(opt.violations.empty()) << opt.status;
  bool optimizer_named = false;
  for (const BoundViolation& v : opt.violations) {
    EXPECT_TRUE(known.count(v.constraint) || v.constraint == "singularity") << v.constraint;
    EXPECT_EQ(v.constraint, to_string(v.id)) << v.constraint;
    if (v.constraint != name) continue;
    optimizer_named = true;
    EXPECT_NEAR(std::abs(v.bound), 0.9, 1e-12);
    EXPECT_GE(std::abs(v.value), 1.2);
    EXPECT_GT(v.excess, 0.29);
  }
  EXPECT_TRUE(optimizer_named);
  EXPECT_TRUE(known.count(opt.tightest.constraint)) << opt.tightest.constraint;

  // The audit of the original plan against the weak limit (in process and `amflat verify`).
  const std::vector<TrajectorySample> samples = plan_file(scene("paper_delivery.yaml"), dir + "/paper_plan", 2);
  ASSERT_GT(samples.size(), 100u);
  double worst_tau2 = 0.0, worst_time = 0.0;
  for (const TrajectorySample& s : samples)
    if (std::abs(s.tau_joints[1]) > worst_tau2) worst_tau2 = std::abs(s.tau_joints[1]), worst_time = s.t;
  ASSERT_GT(worst_tau2, 1.0);
  const TrajectoryAudit audit = audit_trajectory(weak, samples);
  EXPECT_FALSE(audit.within_limits);
  const ConstraintMargin* m = margin_named(audit, name);
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(m->margin, 1.0 - worst_tau2, 1e-12);
  EXPECT_NEAR(std::abs(m->worst), worst_tau2, 1e-12);
  EXPECT_NEAR(m->time, worst_time, 1e-12);
  EXPECT_EQ(audit.binding_constraint, name);
  const std::vector<std::string> audited = audited_constraint_names(weak);
  for (const ConstraintMargin& c : audit.constraints) {
    EXPECT_TRUE(known.count(c.name) || c.name == "clearance" || c.name == "self_clearance") << c.name;
    EXPECT_NE(std::find(audited.begin(), audited.end(), c.name), audited.end()) << c.name;
    if (c.name != name) {
      EXPECT_GE(c.margin, 0.0) << c.name;  // the violation is tau2's alone
    }
  }
  char used[32];
  std::snprintf(used, sizeof used, "%.0f %%", 100.0 * worst_tau2);  // of the 1 N m limit
  EXPECT_TRUE(any_starts_with(audit.findings, std::string("tau2: joint 2 torque reaches ") + used)) << joined(audit.findings);

  const CommandResult verify =
      run_amflat("verify " + weak_path + " " + dir + "/paper_plan/trajectory.csv --out " + dir + "/verify.json");
  EXPECT_EQ(verify.exit_code, 1) << verify.output;
  EXPECT_TRUE(names_whole(verify.output, "tau2")) << verify.output;
  const json verified = json::parse(read_text(dir + "/verify.json"));
  EXPECT_FALSE(verified["feasible"].get<bool>());
  bool reported = false;
  for (const json& c : verified["constraints"]) {
    const std::string n = c["name"];
    EXPECT_TRUE(known.count(n) || n == "clearance" || n == "self_clearance") << n;
    if (n != name) continue;
    reported = true;
    EXPECT_NEAR(c["margin"].get<double>(), m->margin, 1e-12);
  }
  EXPECT_TRUE(reported) << verified["constraints"].dump();
  EXPECT_EQ(verified["stages"]["audit"]["binding_constraint"], name);

  // simulate: the original plan's inputs held on the weak robot warn once, naming tau2, at
  // the first row beyond 1 N m.
  {
    std::string inputs = "t,thrust,tau_x,tau_y,tau_z,tau1,tau2,payload\n";
    std::string first_beyond;
    for (std::size_t i = 0; i < samples.size(); i += 2) {
      const TrajectorySample& s = samples[i];
      char row[512];
      std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", s.t, s.thrust, s.tau_B[0],
                    s.tau_B[1], s.tau_B[2], s.tau_joints[0], s.tau_joints[1], s.payload);
      inputs += row;
      if (first_beyond.empty() && std::abs(s.tau_joints[1]) > 1.0) {
        char t[64];
        std::snprintf(t, sizeof t, "%g", s.t);
        first_beyond = t;
      }
    }
    write_text(dir + "/inputs.csv", inputs);
    const CommandResult sim = run_amflat("simulate " + weak_path + " --duration 0.05 --out " + dir + "/sim.csv --inputs " +
                                         dir + "/inputs.csv");
    EXPECT_EQ(sim.exit_code, 0) << sim.output;
    const auto warnings = warning_names(sim.output);
    ASSERT_EQ(warnings.size(), 1u) << sim.output;
    EXPECT_EQ(warnings[0].first, name);
    EXPECT_EQ(warnings[0].second, first_beyond) << sim.output;
    EXPECT_NE(sim.output.find("s: tau2: joint 2 torque "), std::string::npos) << sim.output;
  }

  // The closed loop: the tracker may not command more than 1 N m, and the summary's peak
  // says the limit was used in full.
  const Model weak_model = make_model(weak);
  const ClosedLoopResult track = simulate_closed_loop(weak_model, task_rest_to_rest(weak), default_clf_qp_options(), {});
  const InputPeak* p = peak_named(track.summary, name);
  ASSERT_NE(p, nullptr);
  EXPECT_DOUBLE_EQ(p->limit, 1.0);
  EXPECT_LE(p->peak, 1.0 + 1e-9);
  EXPECT_GE(p->usage, 1.0 - 1e-9);
  EXPECT_FALSE(track.summary.feasible);
  EXPECT_TRUE(any_starts_with(track.summary.findings, "tau2 reaches 100% of its limit")) << joined(track.summary.findings);
  expect_summary_names_known(track.summary, limit_names(LimitSet(weak_model)));

  // batch --check-expect: `constraint: tau2` matches; the same scene claiming tau1 does not
  // (the match is by name, not by any infeasibility).
  const std::string scenes = folder("tau2_batch");
  write_scene(scenes, "a_weak_tau2.yaml", weak_text);
  write_scene(scenes, "b_claims_tau1.yaml",
              paper_with_joint2_torque("1.0", "expect: {verdict: infeasible, constraint: tau1}"));
  const CommandResult b = batch(scenes, dir + "/batch");
  EXPECT_EQ(b.exit_code, 1) << b.output;
  EXPECT_NE(b.output.find("expectations: 2 declared, 1 met, 1 not met"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("mismatch: b_claims_tau1"), std::string::npos) << b.output;
  EXPECT_EQ(b.output.find("mismatch: a_weak_tau2"), std::string::npos) << b.output;
}

// tau2 at 1.4 N m: the hovers fit within the reserved 1.26 N m (the pick-up needs 1.22), but
// the original motion needs 1.31: the plan slows down and tau2 binds it. Guards against the
// optimizer's tightest limit, the audit's binding constraint and `batch`'s feasible
// expectation disagreeing on the name, and against a plan that leaves the bound.
TEST(LimitStages, Tau2BindsThePlanWhereOnlyTheMotionNeedsMore) {
  const std::string dir = folder("tau2_binds");
  const std::string text = paper_with_joint2_torque("1.4", "expect: {verdict: feasible, constraint: tau2}");
  const Scene scene14 = parse_scene(text, "tau2_1.4.yaml");
  EXPECT_TRUE(hover_failures(scene14, OptimizerOptions{}.reserves).empty());

  const PlanResult original = plan_without_tracking(load_scene_file(scene("paper_delivery.yaml")));
  const PlanResult r = plan_without_tracking(scene14);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_GT(r.optimization.duration, original.optimization.duration + 0.05);  // slower than with 6 N m
  const BoundViolation& tight = r.optimization.tightest;
  EXPECT_EQ(tight.constraint, "tau2");
  EXPECT_EQ(tight.id, (LimitId{LimitKind::JointTorque, 1}));
  EXPECT_NEAR(std::abs(tight.bound), 1.26, 1e-12);
  EXPECT_LE(std::abs(tight.value), 1.26 * (1.0 + 1e-9));
  EXPECT_GT(std::abs(tight.value), 1.25);  // pressed against the bound
  ASSERT_TRUE(r.audit.has_value());
  EXPECT_EQ(r.audit->binding_constraint, "tau2");
  const ConstraintMargin* m = margin_named(*r.audit, "tau2");
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(m->margin, 1.4 - std::abs(tight.value), 1e-3);  // the audit's true limit: the reserve is left

  const std::string scenes = folder("tau2_binds_batch");
  write_scene(scenes, "tau2_binds.yaml", text);
  const CommandResult b = batch(scenes, dir + "/batch");
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("expectations: 1 declared, 1 met, 0 not met"), std::string::npos) << b.output;
}

// The audit's findings are what `amflat verify` and the plan's audit stage give as the
// failure (report.json "failure"), which `batch` matches by name: they must name the limit as
// the set does, as every other stage's sentences do ("tau2: hovering ...", "tau2 reaches 100%
// ...", "tilt: tilt reaches ..."). (It used to write the label alone: "joint 2 torque
// reaches 131 % of its limit (1.31 of 1 N m) at t = 3.38 s".)
TEST(LimitStages, AuditFindingsNameTheViolatedLimit) {
  const std::string dir = folder("audit_names");
  const std::string weak_path = write_scene(dir, "weak_tau2.yaml", paper_with_joint2_torque("1.0"));
  const std::vector<TrajectorySample> samples = plan_file(scene("paper_delivery.yaml"), dir + "/paper_plan", 2);
  const TrajectoryAudit audit = audit_trajectory(load_scene_file(weak_path), samples);
  ASSERT_FALSE(audit.findings.empty());
  EXPECT_TRUE(names_whole(audit.findings.front(), "tau2")) << audit.findings.front();

  const CommandResult verify =
      run_amflat("verify " + weak_path + " " + dir + "/paper_plan/trajectory.csv --out " + dir + "/verify.json");
  EXPECT_EQ(verify.exit_code, 1);
  const json verified = json::parse(read_text(dir + "/verify.json"));
  EXPECT_TRUE(names_whole(verified["failure"].get<std::string>(), "tau2")) << verified["failure"];
}

// tilt_max 0.1 rad on the paper's scene: the hovers are level (no hover failure), so the
// name must come from the motion. Guards against the total tilt reported per axis
// (tilt_roll / tilt_pitch) or under another name by the flatmap warnings, the audit, the
// optimizer, the closed loop or batch, and against the warning's time being wrong.
TEST(LimitStages, TotalTiltIsNamedTiltByEveryStage) {
  const std::string dir = folder("tilt");
  const std::string text = paper_with_tilt_max("0.1", "expect: {verdict: feasible, constraint: tilt}");
  const std::string path = write_scene(dir, "tilt.yaml", text);
  const Scene tilted = parse_scene(text, path);
  const LimitSet set(tilted, LimitReserves{0.0, 0.0, 0.0});
  const std::set<std::string> known = limit_names(set);
  ASSERT_EQ(to_string(LimitId{LimitKind::Tilt, 0}), "tilt");
  ASSERT_TRUE(known.count("tilt"));
  EXPECT_FALSE(known.count("tilt_roll") || known.count("tilt_pitch"));
  EXPECT_DOUBLE_EQ(set.limits()[set.find({LimitKind::Tilt, 0})].limit, 0.1);
  EXPECT_TRUE(hover_failures(tilted, LimitReserves{0.0, 0.0, 0.0}, HoverPoints::EveryTaskPoint).empty());

  // flatmap of the task's rest-to-rest moves (peak CoM acceleration 0.2 g: about 0.2 rad).
  const RestToRestTrajectory moves = task_rest_to_rest(tilted);
  const std::vector<FlatOutputSample> flat = sample_flat(moves, 0.01);
  write_flat_output_csv(dir + "/flat.csv", flat);
  std::string first_beyond;
  double max_tilt = 0.0;
  {
    Model model = make_model(tilted);
    for (const FlatOutputSample& f : flat) {
      set_payload_mass(model, f.payload);
      const FlatnessMap map = flatness_map(model, f.sigma);
      const double tilt = std::acos(std::clamp(map.R_WB(2, 2), -1.0, 1.0));
      max_tilt = std::max(max_tilt, tilt);
      if (first_beyond.empty() && tilt > 0.1 * (1.0 + 1e-9)) {
        char t[64];
        std::snprintf(t, sizeof t, "%g", f.t);
        first_beyond = t;
      }
    }
  }
  ASSERT_GT(max_tilt, 0.15);
  const CommandResult fm = run_amflat("flatmap " + path + " " + dir + "/flat.csv --out " + dir + "/moves.csv");
  EXPECT_EQ(fm.exit_code, 0) << fm.output;
  const auto warnings = warning_names(fm.output);
  ASSERT_FALSE(warnings.empty()) << fm.output;
  bool tilt_warned = false;
  for (const auto& [n, t] : warnings) {
    EXPECT_TRUE(known.count(n)) << n;
    if (n != "tilt") continue;
    EXPECT_FALSE(tilt_warned) << "warned twice";
    tilt_warned = true;
    EXPECT_EQ(t, first_beyond) << fm.output;
  }
  EXPECT_TRUE(tilt_warned) << fm.output;
  EXPECT_NE(fm.output.find("s: tilt: tilt "), std::string::npos) << fm.output;

  // The audit of those moves (verify) and of the original plan (in process).
  const CommandResult verify = run_amflat("verify " + path + " " + dir + "/moves.csv --out " + dir + "/verify.json");
  EXPECT_EQ(verify.exit_code, 1) << verify.output;
  const json verified = json::parse(read_text(dir + "/verify.json"));
  bool reported = false;
  for (const json& c : verified["constraints"]) {
    const std::string n = c["name"];
    EXPECT_TRUE(known.count(n) || n == "clearance" || n == "self_clearance") << n;
    if (n == "tilt") {
      reported = true;
      EXPECT_NEAR(c["worst"].get<double>(), max_tilt, 1e-6);
      EXPECT_LT(c["margin"].get<double>(), -0.05);
    }
  }
  EXPECT_TRUE(reported);
  const std::vector<TrajectorySample> planned = plan_file(scene("paper_delivery.yaml"), dir + "/paper_plan", 2);
  const TrajectoryAudit audit = audit_trajectory(tilted, planned);
  const ConstraintMargin* m = margin_named(audit, "tilt");
  ASSERT_NE(m, nullptr);
  EXPECT_LT(m->margin, 0.0);
  EXPECT_EQ(audit.binding_constraint, "tilt");
  EXPECT_EQ(margin_named(audit, "tilt_roll"), nullptr);

  // The planner keeps within the reserved tilt (0.095 rad) and says tilt binds.
  const PlanResult r = plan_without_tracking(tilted);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_EQ(r.optimization.tightest.constraint, "tilt");
  EXPECT_LE(r.optimization.tightest.value, 0.095 * (1.0 + 1e-9));
  ASSERT_TRUE(r.audit.has_value());
  EXPECT_EQ(r.audit->binding_constraint, "tilt");

  // The closed loop on the moves: a tilt finding by the set's name.
  const Model model = make_model(tilted);
  const ClosedLoopResult track = simulate_closed_loop(model, moves, default_clf_qp_options(), {});
  EXPECT_FALSE(track.summary.feasible_limits);
  EXPECT_FALSE(track.summary.feasible);
  EXPECT_TRUE(any_starts_with(track.summary.findings, "tilt: tilt reaches ")) << joined(track.summary.findings);
  expect_summary_names_known(track.summary, limit_names(LimitSet(model)));

  // batch: the feasible plan binds `tilt`.
  const std::string scenes = folder("tilt_batch");
  write_scene(scenes, "tilt.yaml", text);
  const CommandResult b = batch(scenes, dir + "/batch");
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("expectations: 1 declared, 1 met, 0 not met"), std::string::npos) << b.output;
}

// quad_x_reach: the thrust and torque boxes hold the pick-up hover, the four rotors together
// do not (the front pair would need about 18.5 N of 13). Guards against the rotor limits being
// named otherwise (rotor_1_max, "rotor 1", rotor0_max: off by one) by the hover check,
// check-scene, the planner, the closed loop and batch.
TEST(LimitStages, RotorOneMaxIsNamedRotor1MaxByEveryStage) {
  const std::string path = scene("quad_x_reach.yaml");
  const Scene quad = load_scene_file(path);
  ASSERT_EQ(to_string(LimitId{LimitKind::RotorMax, 0}), "rotor1_max");
  const LimitSet set(quad, LimitReserves{0.0, 0.0, 0.0});
  const std::set<std::string> known = limit_names(set);
  for (const char* n : {"rotor1_min", "rotor1_max", "rotor4_max", "thrust_max", "tau_y"}) EXPECT_TRUE(known.count(n)) << n;
  EXPECT_FALSE(known.count("rotor5_max") || known.count("rotor0_max"));

  const std::vector<std::string> hover = hover_failures(quad, LimitReserves{0.0, 0.0, 0.0}, HoverPoints::EveryTaskPoint);
  ASSERT_FALSE(hover.empty());
  EXPECT_TRUE(starts_with(hover.front(), "rotor1_max: hovering at task.via[0]")) << hover.front();
  EXPECT_GT(number_after(hover.front(), "needs "), 13.0) << hover.front();
  for (const std::string& f : hover) {
    const std::string n = f.substr(0, f.find(':'));
    EXPECT_TRUE(known.count(n)) << f;
    EXPECT_TRUE(starts_with(n, "rotor")) << f;  // the boxes hold: only rotors fail
  }
  const PlanResult r = plan_without_tracking(quad);
  EXPECT_EQ(r.stage, "hover");
  EXPECT_TRUE(starts_with(r.failure, "rotor1_max: ")) << r.failure;

  const CommandResult check = run_amflat("check-scene " + path);
  EXPECT_EQ(check.exit_code, 1) << check.output;
  EXPECT_NE(check.output.find("infeasible    rotor1_max: hovering at task.via[0]"), std::string::npos) << check.output;

  // The closed loop flies the task anyway: the QP keeps the command within the rotors, so
  // rotor 1's peak is its limit, used in full, and named as the set names it.
  const Model model = make_model(quad);
  const ClosedLoopResult track = simulate_closed_loop(model, task_rest_to_rest(quad), default_clf_qp_options(), {});
  const InputPeak* p = peak_named(track.summary, "rotor1_max");
  ASSERT_NE(p, nullptr);
  EXPECT_DOUBLE_EQ(p->limit, 13.0);
  EXPECT_NEAR(p->peak, 13.0, 1e-6);
  EXPECT_GE(p->usage, 1.0 - 1e-6);
  EXPECT_TRUE(any_starts_with(track.summary.findings, "rotor1_max reaches 100% of its limit")) << joined(track.summary.findings);
  expect_summary_names_known(track.summary, limit_names(LimitSet(model)));

  // batch with the shipped expectation {verdict: infeasible, constraint: rotor1_max}.
  const std::string dir = folder("rotor1");
  const std::string scenes = folder("rotor1_batch");
  fs::copy_file(path, scenes + "/quad_x_reach.yaml");
  const CommandResult b = batch(scenes, dir + "/batch");
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("expectations: 1 declared, 1 met, 0 not met"), std::string::npos) << b.output;
}

// =================================================================== 2. rotor columns and verify

// The trajectory file as header -> column, parsed here (not by the library's reader).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> cells;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  double at(std::size_t row, const std::string& name) const { return std::stod(cells[row][column(name)]); }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  return out;
}

Csv read_csv(const std::string& path) {
  Csv csv;
  std::stringstream s(read_text(path));
  std::string line;
  std::getline(s, line);
  csv.header = split(line);
  while (std::getline(s, line))
    if (!line.empty()) csv.cells.push_back(split(line));
  return csv;
}

std::string write_csv(const Csv& csv) {
  auto join = [](const std::vector<std::string>& cells) {
    std::string line;
    for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
    return line + "\n";
  };
  std::string text = join(csv.header);
  for (const auto& row : csv.cells) text += join(row);
  return text;
}

// The rotors of a scene file, read from its text ("- {xyz: [x, y, z], spin: s, thrust:
// [lo, hi], torque_coefficient: c}" lines), not by the scene loader.
struct RotorLine {
  double x, y, z, lo, hi, c;
  int s;  // +1 cw, -1 ccw
};
std::vector<RotorLine> rotor_lines(const std::string& text) {
  static const std::regex line(
      R"(- \{xyz: \[([-0-9.e]+), ([-0-9.e]+), ([-0-9.e]+)\], spin: (cw|ccw), thrust: \[([-0-9.e]+), ([-0-9.e]+)\], torque_coefficient: ([-0-9.e]+)\})");
  std::vector<RotorLine> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    out.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[5]), std::stod(m[6]), std::stod(m[7]),
                   m[4] == "cw" ? 1 : -1});
  }
  return out;
}

// plan on the hexacopter: its trajectory.csv carries rotor1..rotor6 after payload, each row's
// rotor thrusts produce the row's (thrust, tau_B) through an allocation matrix built here
// from the scene text, within each rotor's range; verify accepts the file and refuses it with
// one cell off by 1e-3 N, with a cell out of range, and with a column missing. Guards against
// columns in the wrong order or sign convention (cw/ccw, y/-x), the allocation leaving the
// ranges, and verify not checking the columns, or checking them too loosely.
TEST(RotorColumns, PlannedFileProducesItsWrenchAndVerifyChecksEveryCell) {
  const std::string dir = folder("rotor_columns");
  const std::string hex_path = scene("hex_delivery.yaml");
  const std::vector<RotorLine> rotors = rotor_lines(read_text(hex_path));
  ASSERT_EQ(rotors.size(), 6u);
  EXPECT_DOUBLE_EQ(rotors[0].x, 0.34);
  EXPECT_EQ(rotors[0].s, -1);
  EXPECT_EQ(rotors[1].s, 1);
  Eigen::Matrix<double, 4, 6> A;
  for (int i = 0; i < 6; ++i) A.col(i) << 1.0, rotors[i].y, -rotors[i].x, rotors[i].s * rotors[i].c;

  const CommandResult plan = run_amflat("plan " + hex_path + " --out " + dir + "/plan --no-track");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  const std::string file = dir + "/plan/trajectory.csv";
  Csv csv = read_csv(file);
  const int payload = csv.column("payload");
  ASSERT_GE(payload, 0);
  ASSERT_EQ(csv.header.size(), static_cast<std::size_t>(payload) + 7);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(csv.header[payload + 1 + i], "rotor" + std::to_string(i + 1));
  ASSERT_GT(csv.cells.size(), 500u);

  double lowest = 1e9, highest = 0.0;
  Tally in_range, produces;
  for (std::size_t r = 0; r < csv.cells.size(); ++r) {
    ASSERT_EQ(csv.cells[r].size(), csv.header.size()) << "row " << r;
    Eigen::Matrix<double, 6, 1> f;
    for (int i = 0; i < 6; ++i) {
      f[i] = csv.at(r, "rotor" + std::to_string(i + 1));
      in_range.check(f[i] >= rotors[i].lo && f[i] <= rotors[i].hi,
                     "row " + std::to_string(r) + ", rotor " + std::to_string(i + 1) + ": " + std::to_string(f[i]) + " N");
      lowest = std::min(lowest, f[i]);
      highest = std::max(highest, f[i]);
    }
    const Eigen::Vector4d w(csv.at(r, "thrust"), csv.at(r, "tau_x"), csv.at(r, "tau_y"), csv.at(r, "tau_z"));
    const double mismatch = (A * f - w).norm() / std::max(1.0, w.norm());
    produces.check(mismatch <= 1e-9, "row " + std::to_string(r) + ": relative |A f - w| " + sci(mismatch));
  }
  EXPECT_ALL(in_range);
  EXPECT_ALL(produces);
  EXPECT_GT(highest - lowest, 1.0);  // the rotors really differ: not a trivial equal split

  const CommandResult ok = run_amflat("verify " + hex_path + " " + file + " --out " + dir + "/ok.json");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const json ok_report = json::parse(read_text(dir + "/ok.json"));
  EXPECT_LE(ok_report["stages"]["audit"]["rotor_columns"]["max_relative_mismatch"].get<double>(), 1e-9);
  EXPECT_EQ(ok_report["stages"]["audit"]["rotor_columns"]["outside_samples"], 0);

  // One cell 1e-3 N off: A f misses w by 1e-3 |a_3| / max(1, |w|) there.
  const std::size_t row = 100;
  const int rotor3 = csv.column("rotor3");
  {
    Csv off = csv;
    const double f3 = csv.at(row, "rotor3");
    char cell[64];
    std::snprintf(cell, sizeof cell, "%.17g", f3 + 1e-3);
    off.cells[row][rotor3] = cell;
    write_text(dir + "/off.csv", write_csv(off));
    const CommandResult r = run_amflat("verify " + hex_path + " " + dir + "/off.csv --out " + dir + "/off.json");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("the rotor columns do not produce the thrust and torques"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("dynamics INCONSISTENT"), std::string::npos) << r.output;
    const Eigen::Vector4d w(csv.at(row, "thrust"), csv.at(row, "tau_x"), csv.at(row, "tau_y"), csv.at(row, "tau_z"));
    const double expected = 1e-3 * A.col(2).norm() / std::max(1.0, w.norm());
    const json audit = json::parse(read_text(dir + "/off.json"))["stages"]["audit"]["rotor_columns"];
    EXPECT_NEAR(audit["max_relative_mismatch"].get<double>(), expected, 1e-3 * expected);
    EXPECT_NEAR(audit["mismatch_time_s"].get<double>(), csv.at(row, "t"), 1e-12);
  }
  // A cell beyond its rotor's range (15 N).
  {
    Csv high = csv;
    high.cells[row][rotor3] = "15.5";
    write_text(dir + "/high.csv", write_csv(high));
    const CommandResult r = run_amflat("verify " + hex_path + " " + dir + "/high.csv");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("rotor 3's column reads 15.5 N, outside its range [0.3, 15] N"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("limits VIOLATED"), std::string::npos) << r.output;
  }
  // Five rotor columns for six rotors: bad input, naming both counts.
  {
    Csv five = csv;
    five.header.pop_back();
    for (auto& cells : five.cells) cells.pop_back();
    write_text(dir + "/five.csv", write_csv(five));
    const CommandResult r = run_amflat("verify " + hex_path + " " + dir + "/five.csv");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("5 rotor columns"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("6 rotors"), std::string::npos) << r.output;
  }
}

// report.json's findings list: the failure first, then the audit's and tracking's findings.
// Guards against a sentence listed twice (it was, when the failure is the audit's first
// finding: every `amflat verify` failure, and the plan's audit and tracking stages).
TEST(RotorColumns, ReportFindingsListEachSentenceOnce) {
  const std::string dir = folder("findings_once");
  const std::string hex_path = scene("hex_delivery.yaml");
  ASSERT_EQ(run_amflat("plan " + hex_path + " --out " + dir + "/plan --no-track").exit_code, 0);
  Csv csv = read_csv(dir + "/plan/trajectory.csv");
  csv.cells[100][csv.column("rotor3")] = "15.5";
  write_text(dir + "/high.csv", write_csv(csv));
  EXPECT_EQ(run_amflat("verify " + hex_path + " " + dir + "/high.csv --out " + dir + "/high.json").exit_code, 1);
  const json report = json::parse(read_text(dir + "/high.json"));
  std::vector<std::string> findings = report["findings"].get<std::vector<std::string>>();
  ASSERT_FALSE(findings.empty());
  const std::set<std::string> distinct(findings.begin(), findings.end());
  EXPECT_EQ(distinct.size(), findings.size()) << report["findings"].dump(1);
}

// =================================================================== 3. rotors in the closed loop

// The hexacopter with a thrust box whose low end (1 N) is below what its idling rotors give
// (6 x 0.3 N): the thrust chain may go there, and then no rotor thrusts produce the command.
std::string hex_with_low_thrust_box() {
  return replace_nth(shipped_text("hex_delivery.yaml"), "    tilt_max: 0.6", "    thrust: [1.0, 90.0]\n    tilt_max: 0.6");
}

Eigen::Vector4d commanded_wrench(const Model& model, const UpdateRecord& u) {
  const int k = model.dof();
  return {std::clamp(u.thrust, model.limits.thrust_min, model.limits.thrust_max), u.u_de[k + 1], u.u_de[k + 2],
          u.u_de[k + 3]};
}

Eigen::Vector4d applied_wrench(const TrajectorySample& s) { return {s.thrust, s.tau_B[0], s.tau_B[1], s.tau_B[2]}; }

double rel(const Eigen::Vector4d& w) { return std::max(1.0, w.norm()); }

ClosedLoopOptions every_update() {
  ClosedLoopOptions o;
  o.output_dt = 0.001;  // one sample per update: the applied input of each
  return o;
}

// Started 10 m above its plan, the hexacopter drops its thrust to the box's 1 N, which the
// rotors cannot give: each such command is applied clipped per rotor, counted and reported.
// Checked against the plant's own applied input at every update: it is always a wrench the
// rotors produce (within the polytope), it is the command whenever the update is not
// counted, and a counted update's command really is beyond the rotors (and its applied wrench
// is the allocation clipped per rotor, computed here). Guards against clipping that is not
// counted (or counted when nothing was clipped), an applied wrench outside the rotors' reach,
// and a missing finding.
TEST(RotorClosedLoop, CommandsBeyondTheRotorsAreClippedPerRotorAndCounted) {
  const Scene hex = parse_scene(hex_with_low_thrust_box(), "hex_delivery.yaml (thrust box from 1 N)");
  const Model model = make_model(hex);
  ASSERT_DOUBLE_EQ(model.limits.thrust_min, 1.0);
  const RotorActuation rotors(model.rotors);
  EXPECT_NEAR(rotors.thrust_min(), 1.8, 1e-12);
  const PlanResult plan = plan_without_tracking(hex);
  ASSERT_TRUE(plan.feasible) << plan.failure;
  Disturbances d;
  d.initial_offset = Eigen::VectorXd::Zero(6);
  d.initial_offset[2] = 10.0;
  // The unsaturated error (the default closes a 10 m error as 0.2 m and never asks the rotors
  // for less than they give), at eps 0.25 (at 0.1 the unsaturated step tips the base over).
  ClfQpOptions raw = default_clf_qp_options();
  raw.error_saturation = 0.0;
  raw.clf.epsilon = 0.25;
  const ClosedLoopResult r = simulate_closed_loop(model, *plan.optimization.trajectory, raw, every_update(), d);
  ASSERT_TRUE(r.summary.completed) << r.summary.failure;
  ASSERT_EQ(r.samples.size(), r.updates.size());

  int counted = 0, below_idle = 0;
  Tally reachable, as_commanded, really_beyond, clipped_per_rotor;
  for (std::size_t i = 0; i < r.updates.size(); ++i) {
    const UpdateRecord& u = r.updates[i];
    ASSERT_DOUBLE_EQ(r.samples[i].actual.t, u.t);
    const Eigen::Vector4d w = commanded_wrench(model, u), applied = applied_wrench(r.samples[i].actual);
    const std::string at = "t = " + std::to_string(u.t) + ": command " + str(w) + ", applied " + str(applied);
    reachable.check(rotors.contains(applied, 1e-9 * rel(applied)), at);
    if (!u.rotors_saturated) {
      as_commanded.check((applied - w).norm() <= 1e-9 * rel(w), at);
      continue;
    }
    ++counted;
    below_idle += w[0] < rotors.thrust_min();
    really_beyond.check(!rotors.contains(w, 1e-9 * rel(w)), at);
    // The applied wrench is the reachable one closest to the command: the projection onto the
    // convex set, (w - a) . (v - a) <= 0 for every corner v (all rotors at a bound).
    const Eigen::Index n = rotors.rotors();
    double worst_projection = -1e300;
    for (long corner = 0; corner < (1L << n); ++corner) {
      Eigen::VectorXd f(n);
      for (Eigen::Index j = 0; j < n; ++j) f[j] = (corner >> j) & 1 ? rotors.rotor_max()[j] : rotors.rotor_min()[j];
      worst_projection = std::max(worst_projection, (w - applied).dot(rotors.A() * f - applied));
    }
    clipped_per_rotor.check(worst_projection <= 1e-7 * rel(w) * rel(w), at + ", projection " + sci(worst_projection));
  }
  EXPECT_ALL(reachable);
  EXPECT_ALL(as_commanded);
  EXPECT_ALL(really_beyond);
  EXPECT_ALL(clipped_per_rotor);
  EXPECT_GT(counted, 10);
  EXPECT_GT(below_idle, 0);
  EXPECT_EQ(r.summary.rotor_saturated_updates, counted);
  EXPECT_FALSE(r.summary.feasible);
  EXPECT_TRUE(any_starts_with(r.summary.findings, "the rotors could not produce the commanded thrust and torques "
                                                  "(clipped per rotor) on " +
                                                      std::to_string(counted) + " updates"))
      << joined(r.summary.findings);
  expect_summary_names_known(r.summary, limit_names(LimitSet(model)));
}

// The shipped hexacopter started 1.5 rad off in yaw: the yaw torque presses rotors 2, 4 and 6
// against their minimum (the command on the polytope's boundary), yet the CLF-QP bounds tau_B
// by the rotors' reach at the measured thrust, so nothing needs clipping. Guards against
// commands outside the polytope whenever (thrust, 0) is inside it, and against the plant
// applying anything but the command.
TEST(RotorClosedLoop, QpCommandsStayWithinTheRotorsWhereTheThrustAllows) {
  const Scene hex = load_scene_file(scene("hex_delivery.yaml"));
  const Model model = make_model(hex);
  const RotorActuation rotors(model.rotors);
  const PlanResult plan = plan_without_tracking(hex);
  ASSERT_TRUE(plan.feasible) << plan.failure;
  Disturbances d;
  d.initial_offset = Eigen::VectorXd::Zero(6);
  d.initial_offset[3] = 1.5;
  const ClosedLoopResult r = simulate_closed_loop(model, *plan.optimization.trajectory, default_clf_qp_options(), every_update(), d);
  ASSERT_TRUE(r.summary.completed) << r.summary.failure;
  int on_boundary = 0;
  Tally within, not_counted, as_commanded;
  for (std::size_t i = 0; i < r.updates.size(); ++i) {
    const UpdateRecord& u = r.updates[i];
    ASSERT_TRUE(u.qp_ok) << "t = " << u.t;
    const Eigen::Vector4d w = commanded_wrench(model, u), applied = applied_wrench(r.samples[i].actual);
    ASSERT_TRUE(rotors.contains(Eigen::Vector4d(w[0], 0, 0, 0), -1e-6)) << "t = " << u.t;  // (T, 0) strictly inside
    const std::string at = "t = " + std::to_string(u.t) + ": command " + str(w) + ", margin " +
                           sci(rotors.margin(w).value) + ", applied " + str(applied);
    within.check(rotors.contains(w, 1e-9 * rel(w)), at);
    not_counted.check(!u.rotors_saturated, at);
    as_commanded.check((applied - w).norm() <= 1e-9 * rel(w), at);
    on_boundary += rotors.margin(w).value > -1e-6;
  }
  EXPECT_ALL(within);
  EXPECT_ALL(not_counted);
  EXPECT_ALL(as_commanded);
  EXPECT_GT(on_boundary, 10);  // the rotors' reach really bound the command
  EXPECT_EQ(r.summary.rotor_saturated_updates, 0);
  const InputPeak* p = peak_named(r.summary, "rotor2_min");
  ASSERT_NE(p, nullptr);
  EXPECT_GE(p->usage, 1.0 - 1e-6);
  EXPECT_NEAR(p->peak, 0.3, 1e-6);
}

// A command the rotors can produce to rounding must be applied as commanded (and not counted
// as saturated). Guards against the plant's per-rotor clip distorting reachable commands.
// It failed when the plant clipped an unconstrained allocation per rotor: the shipped
// hexacopter started 20 m above its plan gets, at t = 0.064 s, the QP
// command (T, tau_B) = (12.26 N, -3.08, -1.78, 0.167 N m), 4.5e-12 outside the polytope (it
// sits on a facet; contains() accepts it); RotorActuation::allocate finds no allocation
// within the ranges there and returns the unconstrained least-squares one (a rotor below
// zero), which the plant clips per rotor: it applies (15.75 N, -2.05, -1.19, 0.112 N m),
// 29 % off (3.5 N more thrust, 1 N m less roll torque), and the update counts as
// rotor-saturated; again at t = 0.066 s.
TEST(RotorClosedLoop, ACommandTheRotorsReachIsAppliedAsCommanded) {
  const Scene hex = load_scene_file(scene("hex_delivery.yaml"));
  const Model model = make_model(hex);
  const RotorActuation rotors(model.rotors);
  const PlanResult plan = plan_without_tracking(hex);
  ASSERT_TRUE(plan.feasible) << plan.failure;
  Disturbances d;
  d.initial_offset = Eigen::VectorXd::Zero(6);
  d.initial_offset[2] = 20.0;
  const ClosedLoopResult r = simulate_closed_loop(model, *plan.optimization.trajectory, default_clf_qp_options(), every_update(), d);
  // The run ends singular (a 20 m drop is beyond this robot); its last update flies the
  // feedforward, so it is left out.
  const std::size_t n = r.updates.size() - (r.summary.completed ? 0 : 1);
  Tally as_commanded, not_counted;
  for (std::size_t i = 0; i < n; ++i) {
    const UpdateRecord& u = r.updates[i];
    if (!u.qp_ok) continue;
    const Eigen::Vector4d w = commanded_wrench(model, u), applied = applied_wrench(r.samples[i].actual);
    if (!rotors.contains(w, 1e-9 * rel(w))) continue;
    const std::string at = "t = " + std::to_string(u.t) + ": command " + str(w) + ", margin " +
                           sci(rotors.margin(w).value) + ", applied " + str(applied);
    as_commanded.check((applied - w).norm() <= 1e-6 * rel(w), at);
    not_counted.check(!u.rotors_saturated, at);
  }
  EXPECT_GT(as_commanded.checked, 50);
  EXPECT_ALL(as_commanded);
  EXPECT_ALL(not_counted);
}

// The mechanism of the case above, on the polytope alone: a wrench 1e-12 outside a facet
// (reachable to rounding: contains() accepts it), saturated as the closed loop's plant does
// (rotor_saturated_wrench), should stay that wrench
// to 1e-6. Guards against a mixer that distorts reachable wrenches: allocating without the
// ranges and clipping per rotor (the first plant) moved 200 of the 440 such points on the
// hexacopter's 22 facets by up to 28 %.
TEST(RotorClosedLoop, AWrenchReachableToRoundingSurvivesThePerRotorClip) {
  const Scene hex = load_scene_file(scene("hex_delivery.yaml"));
  const RotorActuation rotors(make_model(hex).rotors);
  const WrenchPolytope& P = rotors.polytope();
  ASSERT_EQ(P.h.size(), 22);
  int checked = 0, kept = 0;
  double worst = 0.0;
  unsigned state = 12345u;
  auto uniform = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / static_cast<double>(1u << 24);
  };
  for (Eigen::Index j = 0; j < P.h.size(); ++j)
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd f(6);
      for (int i = 0; i < 6; ++i) f[i] = 0.3 + 14.7 * uniform();
      for (int i : P.at_max[j]) f[i] = 15.0;
      for (int i : P.at_min[j]) f[i] = 0.3;
      const Eigen::Vector4d w = rotors.A() * f + 1e-12 * P.H.row(j).transpose();
      ASSERT_TRUE(rotors.contains(w)) << "facet " << j;
      const double off = (rotor_saturated_wrench(rotors, w) - w).norm() / rel(w);
      worst = std::max(worst, off);
      kept += off <= 1e-6;
      ++checked;
    }
  ASSERT_EQ(checked, 440);
  EXPECT_EQ(kept, checked) << "worst relative change of the wrench " << worst;
}

// A plan's own trajectory.csv must verify: its rotor columns were written 1 ulp below a rotor's
// minimum (the allocation clamped its scaled variable, not the thrust), and verify's range
// check had no tolerance, so `plan` said feasible and `verify` of its file said infeasible.
// Plan's own audit must check the columns it writes (its report had rotor_columns: null).
TEST(RotorColumns, APlansOwnFileVerifies) {
  const std::string dir = folder("own_file_verifies");
  const std::string coax = scene("coax_x8_delivery.yaml");
  const CommandResult plan = run_amflat("plan " + coax + " --out " + dir + "/plan --no-track --objective time --actuator-reserve 0");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  const CommandResult verify = run_amflat("verify " + coax + " " + dir + "/plan/trajectory.csv");
  EXPECT_EQ(verify.exit_code, 0) << verify.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(dir + "/plan/report.json"));
  ASSERT_TRUE(report["stages"]["audit"]["rotor_columns"].is_object()) << report["stages"]["audit"].dump();
  EXPECT_LE(report["stages"]["audit"]["rotor_columns"]["max_relative_mismatch"].get<double>(), 1e-9);
  EXPECT_EQ(report["stages"]["audit"]["rotor_columns"]["outside_samples"].get<int>(), 0);
  // Every written rotor thrust within its range exactly (no tolerance needed).
  const Csv csv = read_csv(dir + "/plan/trajectory.csv");
  const Scene s = load_scene_file(coax);
  for (std::size_t r = 0; r < s.robot.rotors.size(); ++r) {
    const std::string name = "rotor" + std::to_string(r + 1);
    ASSERT_GE(csv.column(name), 0) << name;
    for (std::size_t row = 0; row < csv.cells.size(); ++row) {
      EXPECT_GE(csv.at(row, name), s.robot.rotors[r].thrust_min) << name << " row " << row;
      EXPECT_LE(csv.at(row, name), s.robot.rotors[r].thrust_max) << name << " row " << row;
    }
  }
}

// The file, the fine check and the audit speak of the same rotor thrusts: the allocation within
// the reserved ranges, the one the plan was made to fly (the file used to hold the allocation
// within the true ranges, 0.46 N away on coax_x8_delivery's rotor 1).
TEST(RotorColumns, TheFileHoldsTheThrustsThePlanWasMadeFor) {
  const Scene coax = load_scene_file(scene("coax_x8_delivery.yaml"));
  const PlanResult plan = plan_without_tracking(coax);
  ASSERT_TRUE(plan.feasible) << plan.failure;
  const LimitSet reserved(coax);
  double worst = 0.0;
  for (const TrajectorySample& t : plan.samples) {
    ASSERT_EQ(t.rotors.size(), 8);
    const RotorActuation::Allocation a =
        reserved.reserved_rotors()->allocate(Eigen::Vector4d(t.thrust, t.tau_B[0], t.tau_B[1], t.tau_B[2]));
    ASSERT_TRUE(a.within_ranges) << t.t;
    worst = std::max(worst, (a.f - t.rotors).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
  const ConstraintMargin* m = margin_named(*plan.audit, "rotor1_max");
  ASSERT_NE(m, nullptr);
  // The fine check's rotor1_max (the optimizer's tightest, at its reserved bound) is what the
  // audit reports, to the sampling of the two grids.
  ASSERT_EQ(plan.optimization.tightest.constraint, "rotor1_max");
  EXPECT_NEAR(m->worst, plan.optimization.tightest.value, 1e-3);
}

// A via point with stop: true is a hover of the plan (a rest knot), so the hover check must
// hold it too, also without a payload change (it checked vias only at payload changes).
TEST(LimitStages, TheHoverCheckHoldsViaPointsWithStop) {
  // quad_x_reach carrying 1 kg from the start: the reaching via is a stop, no payload change.
  std::string text = shipped_text("quad_x_reach.yaml");
  text = replace_nth(text, "  payload: 0.0                           # nothing carried at the start", "  payload: 1.0");
  text = replace_nth(text, "q: [-0.35, 0.0], payload: 1.0}", "q: [-0.35, 0.0], stop: true}");
  const Scene stop = parse_scene(text, "stop.yaml");
  const std::vector<std::string> failures = hover_failures(stop, LimitReserves{});
  EXPECT_TRUE(any_starts_with(failures, "rotor1_max: hovering at task.via[0] (payload 1 kg)")) << joined(failures);
  // Passed moving (no stop), the same via is no hover: the check leaves it to the optimizer.
  const Scene moving = parse_scene(replace_nth(text, ", stop: true}", "}"), "moving.yaml");
  for (const std::string& f : hover_failures(moving, LimitReserves{}))
    EXPECT_EQ(f.find("task.via[0]"), std::string::npos) << f;
}

// Rotor columns are rotor1 .. rotorN: a file with rotor2 .. rotor6 but no rotor1 was read as
// having none, and verify passed it unchecked.
TEST(RotorColumns, AFileMissingRotor1IsBadInput) {
  const std::string dir = folder("missing_rotor1");
  const std::string hex = scene("hex_delivery.yaml");
  ASSERT_EQ(run_amflat("plan " + hex + " --out " + dir + "/plan --no-track").exit_code, 0);
  std::string text = read_text(dir + "/plan/trajectory.csv");
  text.replace(text.find(",rotor1,"), 8, ",other,");
  const std::string path = dir + "/no_rotor1.csv";
  write_text(path, text);
  const CommandResult r = run_amflat("verify " + hex + " " + path);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'rotor2' without 'rotor1'"), std::string::npos) << r.output;
}

// More than kMaxRotors rotors is a named error (the facets grow as n^3: 40 rotors took minutes).
TEST(LimitStages, TooManyRotorsAreBadInput) {
  std::string rotors = "  rotors:\n";
  for (int i = 0; i < 13; ++i)
    rotors += "    - {xyz: [" + std::to_string(0.4 * std::cos(0.483 * i)) + ", " + std::to_string(0.4 * std::sin(0.483 * i)) +
              ", 0], spin: " + (i % 2 ? "cw" : "ccw") + ", thrust: [0, 5], torque_coefficient: 0.015}\n";
  std::string text = shipped_text("hex_delivery.yaml");
  const std::size_t from = text.find("  rotors:"), to = text.find("  limits:");
  text.replace(from, to - from, rotors);
  try {
    parse_scene(text, "many.yaml");
    ADD_FAILURE() << "13 rotors were accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.rotors: has 13 rotors; amflat supports at most 12"), std::string::npos)
        << e.what();
  }
}

// A wrench reachable to rounding (1e-12 outside a facet) is allocated within the ranges with
// A f = w to 1e-9: the unboxed fallback used to put a rotor up to 3.8 N beyond its range.
TEST(RotorColumns, AWrenchOnTheBoundaryIsAllocatedWithinTheRanges) {
  const RotorActuation rotors(make_model(load_scene_file(scene("hex_delivery.yaml"))).rotors);
  const WrenchPolytope& P = rotors.polytope();
  double worst_outside = 0.0, worst_mismatch = 0.0;
  for (Eigen::Index j = 0; j < P.h.size(); ++j) {
    Eigen::VectorXd f = 0.5 * (rotors.rotor_min() + rotors.rotor_max());
    for (int i : P.at_max[j]) f[i] = rotors.rotor_max()[i];
    for (int i : P.at_min[j]) f[i] = rotors.rotor_min()[i];
    const Eigen::Vector4d w = rotors.A() * f + 1e-12 * P.H.row(j).transpose();
    const RotorActuation::Allocation a = rotors.allocate(w);
    EXPECT_TRUE(a.within_ranges) << "facet " << j;
    worst_outside = std::max({worst_outside, (rotors.rotor_min() - a.f).maxCoeff(), (a.f - rotors.rotor_max()).maxCoeff()});
    worst_mismatch = std::max(worst_mismatch, (rotors.A() * a.f - w).norm() / std::max(1.0, w.norm()));
  }
  EXPECT_LE(worst_outside, 0.0);
  EXPECT_LT(worst_mismatch, 1e-9);
}

// A feasible plan never binds a world bound (x_min .. z_max are listed, never binding): an
// expectation naming one can never match and is bad input, like a name the robot lacks.
TEST(LimitStages, AFeasibleExpectationNamingAWorldBoundIsAnError) {
  const std::string scenes = folder("world_bound_expect");
  write_scene(scenes, "x_max.yaml",
              replace_nth(shipped_text("paper_delivery.yaml"), "expect: feasible", "expect: {verdict: feasible, constraint: x_max}"));
  const CommandResult r = batch(scenes, scenes + "/out");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("'x_max' is a world bound, which never binds a feasible plan"), std::string::npos) << r.output;
}

// report.json's robot block describes the rotors and says which boxes the scene gave.
TEST(RotorColumns, TheReportDescribesTheRotors) {
  const std::string dir = folder("report_rotors");
  ASSERT_EQ(run_amflat("plan " + scene("hex_delivery.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  const nlohmann::json robot = nlohmann::json::parse(read_text(dir + "/report.json"))["robot"];
  ASSERT_EQ(robot["rotors"].size(), 6u);
  EXPECT_EQ(robot["rotors"][0]["spin"], "ccw");
  EXPECT_DOUBLE_EQ(robot["rotors"][0]["thrust_max_N"].get<double>(), 15.0);
  EXPECT_FALSE(robot["thrust_box_given"].get<bool>());
  EXPECT_DOUBLE_EQ(robot["speed_max_m_s"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(robot["body_rate_max_rad_s"][1].get<double>(), 1.5);
}

}  // namespace
}  // namespace amflat
