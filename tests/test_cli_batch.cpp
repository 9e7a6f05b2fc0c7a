// `amflat batch` end to end on small scene sets: summary.csv's rows and columns, exit codes
// with and without --check-expect, wrong expectations named, --shard partitions the set,
// --timeout kills a scene without taking the batch down, bad input exits 2.
//
// The sets stay small and fast (CI time): copies of paper_delivery, quad_k0 and blocked (with
// a short planner time limit), and variants of paper_delivery whose thrust limit is below the
// hover, which fail at the "hover" stage in well under a second.
#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace amflat {
namespace {

using namespace amflat::testing;
namespace fs = std::filesystem;

const std::vector<std::string> kColumns = {
    "scene",        "file",          "feasible",       "stage",        "planning_time_s",
    "optimization_time_s", "total_time_s", "trajectory_duration_s", "worst_margin_constraint", "worst_margin",
    "min_clearance_m", "tracking_rms", "robust_success_rate", "robust_worst_error_m", "expected", "matches", "failure"};

// summary.csv as header -> cell maps, one per row (cells may be quoted with "" escapes).
struct Summary {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Summary read_summary(const std::string& dir) {
  const std::vector<std::vector<std::string>> records = parse_csv(read_text(dir + "/summary.csv"));
  Summary s;
  if (records.empty()) return s;
  s.header = records[0];
  for (std::size_t r = 1; r < records.size(); ++r) {
    EXPECT_EQ(records[r].size(), s.header.size()) << "row " << r;
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < std::min(records[r].size(), s.header.size()); ++c) row[s.header[c]] = records[r][c];
    s.rows.push_back(row);
  }
  return s;
}

std::vector<std::string> scene_names(const Summary& s) {
  std::vector<std::string> names;
  for (const auto& row : s.rows) names.push_back(row.at("scene"));
  return names;
}

// A fresh folder for one test's scenes.
std::string folder(const std::string& name) {
  const std::string dir = temp("batch_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void copy_scene(const std::string& name, const std::string& dir) { fs::copy_file(scene(name), dir + "/" + name); }

// paper_delivery with a thrust limit below its hover (31.3 N): infeasible at the hover stage,
// naming thrust_max; `expect` replaced by the given line.
void weak_scene(const std::string& path, const std::string& expect_line) {
  std::string text = read_text(scene("paper_delivery.yaml"));
  const auto thrust = text.find("thrust: [2.0, 80.0]");
  const auto expect = text.find("expect: feasible");
  ASSERT_NE(thrust, std::string::npos);
  ASSERT_NE(expect, std::string::npos);
  text.replace(thrust, 19, "thrust: [2.0, 30.0]");
  text.replace(expect, 16, expect_line);
  write_text(path, text);
}

double number(const std::map<std::string, std::string>& row, const std::string& column) {
  const std::string& cell = row.at(column);
  EXPECT_FALSE(cell.empty()) << column;
  return cell.empty() ? -1.0 : std::stod(cell);
}

TEST(CliBatch, PlansEverySceneAndSummarizesTheReports) {
  const std::string scenes = folder("set");
  for (const char* name : {"paper_delivery.yaml", "quad_k0.yaml", "blocked.yaml"}) copy_scene(name, scenes);
  write_text(scenes + "/notes.txt", "not a scene\n");  // ignored: folders give their *.yaml files
  const std::string out = temp("batch_set_out");
  fs::remove_all(out);
  const CommandResult r =
      run_amflat("batch " + scenes + " --out " + out + " --jobs 2 --planner-time-limit 0.5 --check-expect");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Not a terminal: one plain line per finished scene.
  EXPECT_NE(r.output.find("[3/3] "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("expectations: 3 declared, 3 met, 0 not met"), std::string::npos) << r.output;

  const Summary s = read_summary(out);
  EXPECT_EQ(s.header, kColumns);
  ASSERT_EQ(s.rows.size(), 3u);
  EXPECT_EQ(scene_names(s), (std::vector<std::string>{"blocked", "paper_delivery", "quad_k0"}));  // sorted by path

  const auto& blocked = s.rows[0];
  EXPECT_EQ(blocked.at("file"), scenes + "/blocked.yaml");
  EXPECT_EQ(blocked.at("feasible"), "false");
  EXPECT_EQ(blocked.at("stage"), "waypoints");
  EXPECT_NE(blocked.at("failure").find("no collision-free path"), std::string::npos) << blocked.at("failure");
  EXPECT_EQ(blocked.at("expected"), "infeasible (waypoints)");
  EXPECT_EQ(blocked.at("matches"), "true");
  EXPECT_EQ(blocked.at("trajectory_duration_s"), "");
  EXPECT_GE(number(blocked, "planning_time_s"), 0.5);

  for (const auto* row : {&s.rows[1], &s.rows[2]}) {
    const std::string name = row->at("scene");
    EXPECT_EQ(row->at("feasible"), "true") << name;
    EXPECT_EQ(row->at("stage"), "") << name;
    EXPECT_EQ(row->at("failure"), "") << name;
    EXPECT_EQ(row->at("expected"), "feasible") << name;
    EXPECT_EQ(row->at("matches"), "true") << name;
    EXPECT_GT(number(*row, "trajectory_duration_s"), 1.0) << name;
    EXPECT_GT(number(*row, "planning_time_s"), 0.0) << name;
    EXPECT_GT(number(*row, "optimization_time_s"), 0.0) << name;
    EXPECT_GE(number(*row, "total_time_s"), number(*row, "planning_time_s") + number(*row, "optimization_time_s"))
        << name;
    EXPECT_FALSE(row->at("worst_margin_constraint").empty()) << name;
    EXPECT_GE(number(*row, "worst_margin"), 0.0) << name;
    EXPECT_GE(number(*row, "min_clearance_m"), 0.05) << name;  // the scenes' world.clearance
    EXPECT_GT(number(*row, "tracking_rms"), 0.0) << name;
    EXPECT_LT(number(*row, "tracking_rms"), 0.01) << name;  // inside the 1 cm tube
    // Full precision: the times' 17 significant digits read back exactly.
    const std::string& cell = row->at("trajectory_duration_s");
    EXPECT_GE(cell.size(), 15u) << cell;
    EXPECT_TRUE(exists(out + "/" + name + "/report.json")) << name;
    EXPECT_TRUE(exists(out + "/" + name + "/trajectory.csv")) << name;
    EXPECT_TRUE(exists(out + "/" + name + "/plan.log")) << name;
  }
  const std::string md = read_text(out + "/summary.md");
  EXPECT_NE(md.find("3 scenes: 2 feasible, 1 infeasible"), std::string::npos) << md;
  EXPECT_NE(md.find("| paper_delivery |"), std::string::npos) << md;
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 4 + 2 + 3);  // title, counts, header, rule, rows
}

// The regression suite: every shipped scene, planned by the batch, meets its `expect`. Each
// scene's verdict is checked on its own row, so a mismatch names the scene. Tracking is skipped
// and the planner's limit is 2 s per leg (blocked.yaml stops there instead of at 5 s); the
// feasible scenes' plans are checked in full by ShippedScene (test_cli_plan.cpp).
TEST(CliBatch, ShippedScenesMeetTheirExpectations) {
  const std::string out = temp("batch_shipped_out");
  fs::remove_all(out);
  const CommandResult r = run_amflat("batch " + std::string(AMFLAT_SOURCE_DIR) + "/scenes --out " + out +
                                     " --check-expect --jobs 2 --no-track --planner-time-limit 2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const Summary s = read_summary(out);
  EXPECT_GE(s.rows.size(), 12u);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(std::string(AMFLAT_SOURCE_DIR) + "/scenes"))
    files += entry.path().extension() == ".yaml";
  EXPECT_EQ(s.rows.size(), files);

  // The verdicts the scene files declare (a new scene is checked through its `expect` alone).
  const std::map<std::string, std::string> expected = {
      {"blocked", "infeasible (waypoints)"},
      {"infeasible_torque", "infeasible (tau2)"},
      {"overload", "infeasible (thrust_max)"},
      {"heavy_payload", "feasible (thrust_max)"},
      {"quad_x_reach", "infeasible (rotor1_max)"},
      {"coax_x8_delivery", "infeasible (robustness)"},  // a stage this run skips: feasible here
  };
  for (const auto& row : s.rows) {
    const std::string& name = row.at("scene");
    EXPECT_NE(row.at("expected"), "") << name << ": no expect";
    EXPECT_EQ(row.at("matches"), "true") << name << ": expected " << row.at("expected") << ", got feasible "
                                         << row.at("feasible") << " " << row.at("stage") << " "
                                         << row.at("worst_margin_constraint") << " " << row.at("failure");
    const auto it = expected.find(name);
    const std::string want = it != expected.end() ? it->second : "feasible";
    EXPECT_EQ(row.at("expected"), want) << name;
    const bool skipped_stage = want.find("(robustness)") != std::string::npos;
    EXPECT_EQ(row.at("feasible"), want.rfind("feasible", 0) == 0 || skipped_stage ? "true" : "false") << name;
  }
  const std::map<std::string, std::string> stages = {{"blocked", "waypoints"}, {"infeasible_torque", "hover"}, {"overload", "hover"}, {"quad_x_reach", "hover"}};
  for (const auto& row : s.rows) {
    const auto it = stages.find(row.at("scene"));
    EXPECT_EQ(row.at("stage"), it != stages.end() ? it->second : "") << row.at("scene");
  }
  const std::vector<std::string> names = scene_names(s);
  for (const auto& [name, stage] : stages) EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  EXPECT_NE(r.output.find("0 not met"), std::string::npos) << r.output;
}

TEST(CliBatch, AllFeasibleExitsZeroWithoutCheckExpect) {
  const std::string out = temp("batch_feasible_out");
  fs::remove_all(out);
  const CommandResult r = run_amflat("batch " + scene("quad_k0.yaml") + " --out " + out + " --no-track");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Summary s = read_summary(out);
  ASSERT_EQ(s.rows.size(), 1u);
  EXPECT_EQ(s.rows[0].at("feasible"), "true");
  EXPECT_EQ(s.rows[0].at("tracking_rms"), "");  // not tracked
}

TEST(CliBatch, WrongExpectationsExitOneNamingTheScenes) {
  const std::string scenes = folder("expect");
  weak_scene(scenes + "/weak_declared_feasible.yaml", "expect: feasible");
  weak_scene(scenes + "/weak_wrong_constraint.yaml", "expect: {verdict: infeasible, constraint: tau1}");
  weak_scene(scenes + "/weak_right.yaml", "expect: {verdict: infeasible, constraint: thrust_max}");
  weak_scene(scenes + "/weak_undeclared.yaml", "");
  const std::string out = temp("batch_expect_out");
  fs::remove_all(out);

  const CommandResult checked = run_amflat("batch " + scenes + " --out " + out + " --check-expect");
  EXPECT_EQ(checked.exit_code, 1) << checked.output;
  EXPECT_NE(checked.output.find("mismatch: weak_declared_feasible"), std::string::npos) << checked.output;
  EXPECT_NE(checked.output.find("mismatch: weak_wrong_constraint"), std::string::npos) << checked.output;
  EXPECT_EQ(checked.output.find("mismatch: weak_right"), std::string::npos) << checked.output;
  EXPECT_EQ(checked.output.find("mismatch: weak_undeclared"), std::string::npos) << checked.output;
  EXPECT_NE(checked.output.find("expectations: 3 declared, 1 met, 2 not met"), std::string::npos) << checked.output;

  const Summary s = read_summary(out);
  ASSERT_EQ(s.rows.size(), 4u);
  std::map<std::string, std::string> matches, stages;
  for (const auto& row : s.rows) {
    matches[row.at("scene")] = row.at("matches");
    stages[row.at("scene")] = row.at("stage");
    EXPECT_EQ(row.at("feasible"), "false");
    EXPECT_NE(row.at("failure").find("thrust_max"), std::string::npos) << row.at("failure");
  }
  EXPECT_EQ(matches["weak_declared_feasible"], "false");
  EXPECT_EQ(matches["weak_wrong_constraint"], "false");
  EXPECT_EQ(matches["weak_right"], "true");
  EXPECT_EQ(matches["weak_undeclared"], "");
  EXPECT_EQ(stages["weak_right"], "hover");

  // Only the scenes that declare an expectation count.
  const CommandResult right = run_amflat("batch " + scenes + "/weak_right.yaml " + scenes +
                                         "/weak_undeclared.yaml --out " + out + " --check-expect");
  EXPECT_EQ(right.exit_code, 0) << right.output;
  // Without --check-expect the verdicts decide: none is feasible.
  const CommandResult unchecked = run_amflat("batch " + scenes + "/weak_right.yaml --out " + out);
  EXPECT_EQ(unchecked.exit_code, 1) << unchecked.output;
}

// An expected constraint is a name of the robot's constraints (or, for an infeasible plan, a
// stage): `thrust` (not thrust_max), a joint the robot lacks, or a stage for a feasible plan
// can never match and are bad input, reported before anything is planned.
TEST(CliBatch, ExpectedConstraintsMustBeNamesOfTheRobotOrAStage) {
  const std::string scenes = folder("expect_names");
  weak_scene(scenes + "/prefix.yaml", "expect: {verdict: infeasible, constraint: thrust}");
  weak_scene(scenes + "/stage.yaml", "expect: {verdict: infeasible, constraint: hover}");
  weak_scene(scenes + "/unknown_joint.yaml", "expect: {verdict: infeasible, constraint: tau3}");
  weak_scene(scenes + "/feasible_stage.yaml", "expect: {verdict: feasible, constraint: hover}");
  const std::string out = temp("batch_expect_names_out");
  fs::remove_all(out);
  const CommandResult r = run_amflat("batch " + scenes + " --out " + out + " --check-expect");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("unknown_joint.yaml: expect.constraint: 'tau3' is neither a constraint of this robot (k = 2) "
                          "nor a stage; one of: thrust_min, thrust_max,"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("feasible_stage.yaml: expect.constraint: 'hover' is not a constraint of this robot (k = 2); "
                          "a feasible plan binds one of: thrust_min"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("prefix.yaml: expect.constraint: 'thrust' is neither"), std::string::npos) << r.output;
  std::map<std::string, std::string> matches, stage;
  for (const auto& row : read_summary(out).rows) matches[row.at("scene")] = row.at("matches"), stage[row.at("scene")] = row.at("stage");
  EXPECT_EQ(matches["stage"], "true");
  for (const char* bad : {"prefix", "unknown_joint", "feasible_stage"}) {
    EXPECT_EQ(stage[bad], "error") << bad;  // not planned
    EXPECT_EQ(matches[bad], "false") << bad;
  }
}

TEST(CliBatch, ShardsPartitionTheSortedSet) {
  const std::string scenes = folder("shard");
  for (const char* name : {"a", "b", "c", "d"}) weak_scene(scenes + "/" + name + ".yaml", "expect: infeasible");
  write_text(scenes + "/e.yaml", "name: [unclosed\n");  // does not load: an error row, never run
  std::vector<std::string> seen;
  for (const char* shard : {"1/2", "2/2"}) {
    const std::string out = temp(std::string("batch_shard_out") + shard[0]);
    fs::remove_all(out);
    const CommandResult r = run_amflat("batch " + scenes + " --out " + out + " --shard " + shard);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    const std::vector<std::string> names = scene_names(read_summary(out));
    seen.insert(seen.end(), names.begin(), names.end());
    if (shard[0] == '1') {
      EXPECT_EQ(names, (std::vector<std::string>{"a", "c", "e"}));
    } else {
      EXPECT_EQ(names, (std::vector<std::string>{"b", "d"}));
    }
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<std::string>{"a", "b", "c", "d", "e"}));

  // The unreadable scene fails --check-expect (its expectation cannot be known).
  const std::string out = temp("batch_shard_out_check");
  fs::remove_all(out);
  const CommandResult r = run_amflat("batch " + scenes + " --out " + out + " --shard 1/2 --check-expect");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("mismatch: e ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not load"), std::string::npos) << r.output;
  const Summary s = read_summary(out);
  ASSERT_EQ(s.rows.size(), 3u);
  EXPECT_EQ(s.rows[2].at("stage"), "error");
  EXPECT_NE(s.rows[2].at("failure").find("e.yaml:"), std::string::npos) << s.rows[2].at("failure");
  EXPECT_FALSE(exists(out + "/e/plan.log"));
  EXPECT_EQ(s.rows[0].at("matches"), "true");
}

TEST(CliBatch, TimeoutKillsASceneNotTheBatch) {
  // Two files with the same stem: their sub-folders are told apart.
  const std::string scenes = folder("timeout");
  fs::create_directories(scenes + "/x");
  fs::create_directories(scenes + "/y");
  copy_scene("quad_k0.yaml", scenes + "/x");
  copy_scene("quad_k0.yaml", scenes + "/y");
  const std::string out = temp("batch_timeout_out");
  fs::remove_all(out);
  const CommandResult r = run_amflat("batch " + scenes + "/y " + scenes + "/x --out " + out + " --timeout 0.01 --jobs 2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const Summary s = read_summary(out);
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(scene_names(s), (std::vector<std::string>{"quad_k0", "quad_k0_2"}));
  EXPECT_EQ(s.rows[0].at("file"), scenes + "/x/quad_k0.yaml");
  for (const auto& row : s.rows) {
    EXPECT_EQ(row.at("feasible"), "false");
    EXPECT_EQ(row.at("stage"), "timeout");
    EXPECT_NE(row.at("failure").find("0.01 s"), std::string::npos) << row.at("failure");
    EXPECT_GE(number(row, "total_time_s"), 0.01);
    EXPECT_LT(number(row, "total_time_s"), 1.0);
    EXPECT_FALSE(exists(out + "/" + row.at("scene") + "/report.json"));
  }
  // A timeout is no verdict: it never meets an expectation.
  const CommandResult checked =
      run_amflat("batch " + scenes + "/x --out " + out + " --timeout 0.01 --check-expect");
  EXPECT_EQ(checked.exit_code, 1) << checked.output;
  EXPECT_NE(checked.output.find("mismatch: quad_k0 ("), std::string::npos) << checked.output;
  EXPECT_NE(checked.output.find("got timeout"), std::string::npos) << checked.output;
}

TEST(CliBatch, BadInputExitsTwo) {
  const std::string empty = folder("empty");
  const std::string out = temp("batch_bad_out");
  fs::remove_all(out);
  const std::string quad = scene("quad_k0.yaml");
  EXPECT_EQ(run_amflat("batch /nonexistent/amflat/x.yaml --out " + out).exit_code, 2);
  EXPECT_EQ(run_amflat("batch " + quad + " /nonexistent/amflat --out " + out).exit_code, 2);
  const CommandResult none = run_amflat("batch " + empty + " --out " + out);
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("no scene files"), std::string::npos) << none.output;
  for (const char* shard : {"0/2", "3/2", "1/0", "2", "a/b", "1/2/3", "-1/2"}) {
    const CommandResult r = run_amflat("batch " + quad + " --out " + out + " --shard " + shard);
    EXPECT_EQ(r.exit_code, 2) << shard << ": " << r.output;
  }
  EXPECT_EQ(run_amflat("batch " + quad + " --out " + out + " --jobs 0").exit_code, 2);
  EXPECT_EQ(run_amflat("batch " + quad + " --out " + out + " --timeout -1").exit_code, 2);
  EXPECT_EQ(run_amflat("batch " + quad).exit_code, 2);  // no --out
  EXPECT_FALSE(exists(out + "/summary.csv"));
}

}  // namespace
}  // namespace amflat
