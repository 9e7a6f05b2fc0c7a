// verify, report, plan and batch on bad input, with the contract of test_cli_bad_input.cpp (exit
// 2, a message naming the file and the field, line or column, never a signal or a hang, no
// output left behind, no temporary file), and their outputs written all or nothing. Scene files
// for plan and verify are covered there (scene_readers). Bad input fails before any planning:
// only the few tests that need a plan's files run one.
#include "bad_input_harness.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace amflat {
namespace {

using namespace amflat::testing;
using namespace amflat::bad_input;
using json = nlohmann::json;

const std::string kScene = scene("paper_delivery.yaml");

// A valid trajectory file of the default scene (0.1 s of hover, simulated: fast), as text cells.
CsvText hover_trajectory(const std::string& name) {
  const std::string path = path_for(name);
  const CommandResult r = run_amflat("simulate " + kScene + " --duration 0.1 --out " + path);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return CsvText::load(path);
}

// The text cut in the middle of line `line` (1-based): a file truncated mid-row.
std::string cut_in_line(const std::string& text, int line) {
  std::size_t start = 0;
  for (int l = 1; l < line; ++l) start = text.find('\n', start) + 1;
  const std::size_t end = text.find('\n', start);
  return text.substr(0, start + (end - start) / 2);
}

// The directory's entries that are temporary files of an atomic write.
std::string temporary_files_in(const std::string& dir) {
  std::string names;
  std::error_code error;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error))
    if (it->path().filename().string().find(".tmp") != std::string::npos) names += " " + it->path().filename().string();
  return names;
}

// =============================================================================================
// verify SCENE TRAJECTORY: the trajectory file

Case verify_case(const std::string& trajectory, const std::vector<std::string>& mentions, const std::string& tag,
                 const std::string& scene_path = kScene) {
  const std::string out = fresh_out(tag + "_verify.json");
  return {tag, "verify " + scene_path + " " + trajectory + " --out " + out, out, false, mentions};
}

TEST(VerifyBadInput, TrajectoryFilesThatAreNotReadable) {
  const std::string missing = missing_file("verify_missing.csv");
  const std::string dir = make_directory("verify_dir.csv");
  const std::string empty = write_file("verify_empty.csv", "");
  const std::string junk = write_file("verify_garbage.csv", garbage(11, 4096));
  const std::string header = hover_trajectory("verify_base0.csv").keep_rows(0).write("verify_header.csv");
  expect_all_rejected({verify_case(missing, {missing + ": cannot open the file"}, "missing"),
                       verify_case(dir, {dir + ": is a directory, not a CSV file"}, "dir"),
                       verify_case(empty, {empty + ": empty file (expected a header row)"}, "empty"),
                       verify_case(junk, {junk + ":"}, "garbage"),
                       verify_case(header, {header + ": no samples (only a header)"}, "header")});
}

TEST(VerifyBadInput, UnreadableTrajectoryFile) {
  const std::string valid = hover_trajectory("verify_base1.csv").write("verify_readable.csv");
  const std::string path = unreadable_copy("verify_unreadable.csv", valid);
  if (path.empty()) GTEST_SKIP() << "this process can read a mode-000 file (root): nothing to test";
  expect_all_rejected({verify_case(path, {path + ": cannot open the file"}, "unreadable")});
}

TEST(VerifyBadInput, DamagedTrajectoryFilesNameTheLineAndColumn) {
  const CsvText base = hover_trajectory("verify_base2.csv");
  ASSERT_GE(base.rows.size(), 8u);
  const std::string t2 = base.rows[2][0];
  const std::string truncated = write_file("verify_truncated.csv", cut_in_line(base.text(), 5));
  const std::string no_thrust = CsvText(base).drop_column("thrust").write("verify_no_thrust.csv");
  const std::string nan = CsvText(base).set(2, "x", "nan").write("verify_nan.csv");
  const std::string inf = CsvText(base).set(3, "tau1", "-inf").write("verify_inf.csv");
  const std::string repeated = CsvText(base).set(3, "t", t2).write("verify_t_repeated.csv");
  const std::string back = CsvText(base).set(3, "t", "0").write("verify_t_back.csv");
  const std::string uneven = CsvText(base).set(3, "t", "0.029").write("verify_t_uneven.csv");
  CsvText sparse = base;  // every other row: uniform, but 0.02 s apart
  for (std::size_t r = 1; r < sparse.rows.size(); ++r) sparse.rows.erase(sparse.rows.begin() + static_cast<long>(r));
  const std::string wide = sparse.write("verify_t_wide.csv");
  const std::string times = "column 't': ";
  expect_all_rejected({
      verify_case(truncated, {truncated + ":5: row has ", "cells, header has 32"}, "truncated"),
      verify_case(no_thrust, {no_thrust + ":1: missing column 'thrust'"}, "no_thrust"),
      verify_case(nan, {nan + ":4: column 'x': expected a finite number, got 'nan'"}, "nan"),
      verify_case(inf, {inf + ":5: column 'tau1': expected a finite number, got '-inf'"}, "inf"),
      verify_case(repeated, {repeated + ":5: " + times + "times must increase"}, "repeated"),
      verify_case(back, {back + ":5: " + times + "times must increase (t = 0 s after 0.02 s; a time repeats only where 'payload' changes)"}, "back"),
      verify_case(uneven, {uneven + ":5: " + times + "samples must be uniformly spaced (this one by 0.009 s, the grid by 0.01 s)"},
                  "uneven"),
      verify_case(wide, {wide + ":3: " + times + "samples must be spaced by more than 0 and at most 0.01 s (this one by 0.02 s)"},
                  "wide"),
  });
}

TEST(VerifyBadInput, JointCountsThatDoNotMatchTheScene) {
  const CsvText base = hover_trajectory("verify_base3.csv");
  CsvText one_joint = base;
  for (const char* column : {"q2", "dq2", "ddq2", "tau2"}) one_joint.drop_column(column);
  const std::string fewer = one_joint.write("verify_k1.csv");
  const std::string more = CsvText(base).add_column("q3", "0").write("verify_k3.csv");
  const std::string k2 = base.write("verify_k2.csv");
  expect_all_rejected({
      verify_case(fewer, {fewer + ":1: missing column 'q2' (the scene's arm has 2 joints)"}, "k1"),
      verify_case(more, {more + ":1: column 'q3': the file has more joints than the scene's arm (2)"}, "k3"),
      verify_case(k2, {k2 + ":1: column 'q1': the file has more joints than the scene's arm (0)"}, "k2_for_k0",
                  scene("quad_k0.yaml")),
  });
}

TEST(VerifyBadOptions, ClearanceAndOutputPath) {
  const std::string valid = hover_trajectory("verify_base4.csv").write("verify_valid.csv");
  std::vector<Case> cases;
  for (const std::string value : {"nan", "-1", "inf", "abc", "1e999"}) {
    const std::string out = fresh_out("verify_clearance_" + std::to_string(cases.size()) + ".json");
    cases.push_back({"--clearance " + value, "verify " + kScene + " " + valid + " --clearance " + value + " --out " + out,
                     out, false, {"--clearance: must be a finite number in [0, inf) m, got '" + value + "'"}});
  }
  const std::string no_dir = path_for("verify_no_such_dir/report.json");
  const std::string dir = make_directory("verify_out_is_dir.json");
  cases.push_back({"--out in a missing folder", "verify " + kScene + " " + valid + " --out " + no_dir, no_dir, false,
                   {no_dir + ": cannot open file for writing (No such file or directory)"}});
  cases.push_back({"--out a folder", "verify " + kScene + " " + valid + " --out " + dir, "", false,
                   {dir + ": is a directory; amflat writes only regular files, character devices and FIFOs"}});
  expect_all_rejected(cases);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_EQ(temporary_files_of(dir), "");
}

// =============================================================================================
// plan: options (refused before the scene is planned) and its output folder

TEST(PlanBadOptions, OutOfRangeAndNonFiniteValuesAreNamedAndRefusedAtOnce) {
  const std::vector<std::pair<std::string, std::string>> options = {
      {"--dt nan", "--dt: must be a finite number in [0.0001, 0.005] s, got 'nan'"},
      {"--dt inf", "--dt: must be a finite number in [0.0001, 0.005] s, got 'inf'"},
      {"--dt 0", "--dt: must be a finite number in [0.0001, 0.005] s"},
      {"--dt -0.001", "--dt: must be a finite number in [0.0001, 0.005] s"},
      {"--dt 0.01", "--dt: must be a finite number in [0.0001, 0.005] s"},
      {"--dt 1e-5", "--dt: must be a finite number in [0.0001, 0.005] s, got '1e-5'"},  // once: 349 MB of trajectory.csv
      {"--dt 1e-300", "--dt: must be a finite number in [0.0001, 0.005] s"},
      {"--planner-iterations 0", "--planner-iterations: must be a whole number in [1, 100000000]"},
      {"--tube-position inf", "--tube-position: must be a finite number in (0, 10] m"},
      {"--tube-angle 0", "--tube-angle: must be a finite number in (0, 3.14159] rad"},
      {"--dt abc", "--dt: must be a finite number"},
      {"--time-weight nan", "--time-weight: must be a finite number in [0, 1e+09], got 'nan'"},
      {"--time-weight inf", "--time-weight: must be a finite number in [0, 1e+09]"},
      {"--time-weight -1", "--time-weight: must be a finite number in [0, 1e+09]"},
      {"--time-weight 1e308", "--time-weight: must be a finite number in [0, 1e+09]"},
      {"--actuator-reserve nan", "--actuator-reserve: must be a finite number in [0, 0.5), got 'nan'"},
      {"--actuator-reserve -0.1", "--actuator-reserve: must be a finite number in [0, 0.5)"},
      {"--actuator-reserve 0.5", "--actuator-reserve: must be a finite number in [0, 0.5)"},
      {"--actuator-reserve inf", "--actuator-reserve: must be a finite number in [0, 0.5)"},
      {"--planner-time-limit nan", "--planner-time-limit: must be a finite number in (0, 3600] s, got 'nan'"},
      {"--planner-time-limit inf", "--planner-time-limit: must be a finite number in (0, 3600] s"},
      {"--planner-time-limit 0", "--planner-time-limit: must be a finite number in (0, 3600] s"},
      {"--planner-time-limit 1e300", "--planner-time-limit: must be a finite number in (0, 3600] s"},
      {"--seed 0", "--seed: must be a whole number in [1, 4294967295], got '0'"},
      {"--seed -1", "--seed: must be a whole number in [1, 4294967295]"},
      {"--seed 1e3", "--seed: must be a whole number in [1, 4294967295], got '1e3'"},
      {"--seed 4294967296", "--seed: must be a whole number in [1, 4294967295]"},
      {"--seed 99999999999999999999", "--seed: must be a whole number in [1, 4294967295]"},
      {"--ipopt-print-level 13", "--ipopt-print-level"},
      {"--objective fastest", "--objective"},
      // The robustness trials' ranges.
      {"--trials 1001", "--trials: must be a whole number in [0, 1000]"},
      {"--trials -1", "--trials: must be a whole number in [0, 1000]"},
      {"--mass-error nan", "--mass-error: must be a finite number in [0, 0.9], got 'nan'"},
      {"--mass-error 1", "--mass-error: must be a finite number in [0, 0.9]"},
      {"--wind -1", "--wind: must be a finite number in [0, 50] m/s"},
      {"--wind inf", "--wind: must be a finite number in [0, 50] m/s"},
      {"--motor-lag 2", "--motor-lag: must be a finite number in [0, 1] s"},
      {"--noise-position -0.001", "--noise-position: must be a finite number in [0, 10] m"},
      {"--drag-area -1", "--drag-area: must be a finite number in [0, 100] m^2"},
      {"--min-success 1.5", "--min-success: must be a finite number in [0, 1]"},
      {"--jobs 0", "--jobs: must be a whole number in [1, 1024]"},
  };
  std::vector<Case> cases;
  for (const auto& [option, message] : options) {
    const std::string dir = fresh_out("plan_opt_" + std::to_string(cases.size()));
    cases.push_back({option, "plan " + kScene + " " + option + " --out " + dir, dir, true, {message}});
  }
  for (const Outcome& o : expect_all_rejected(cases)) EXPECT_LT(o.seconds, 10.0);
}

// (Once a bug, found by this test and fixed:) --actuator-reserve 0.5 and inf were accepted (the
// hover check ran before the optimizer's option check: exit 1, "thrust_max ... above -inf N"),
// --time-weight 1e308 ran Ipopt into Invalid_Number_Detected (exit 1), and --time-weight nan and
// --actuator-reserve -0.1 were refused only after the waypoints were planned, as "optimizer
// options out of range" without naming the option.

TEST(PlanBadOptions, AnUnusableOutFolderIsRefusedBeforePlanning) {
  // The blocked scene plans for the whole time limit (no path): a refusal within it came first.
  const std::string file = write_file("plan_out_is_file", "x");
  const std::string blocked = scene("blocked.yaml") + " --planner-time-limit 10";
  const std::vector<Case> cases = {
      {"--out a file", "plan " + blocked + " --out " + file, "", false,
       {"--out " + file + ": cannot create the output folder"}},
      {"--out under a file", "plan " + blocked + " --out " + file + "/sub", "", false,
       {"--out " + file + "/sub: cannot create the output folder"}},
  };
  for (const Outcome& o : expect_all_rejected(cases)) EXPECT_LT(o.seconds, 5.0) << "refused only after planning";
  EXPECT_EQ(read_text(file), "x");
}

// A write that fails midway (a file size limit of 200 blocks: waypoints.csv fits, the longer
// trajectory.csv does not) removes what the plan already wrote and every temporary file.
TEST(PlanOutputs, AFailedWriteLeavesNoPlanFilesAndNoTemporaryFiles) {
  const std::string dir = fresh_out("plan_write_fails");
  const CommandResult r = run_shell("trap '' XFSZ; ulimit -f 200; " + std::string(AMFLAT_EXECUTABLE) + " plan " +
                                    kScene + " --out " + dir + " --no-track");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir + "/trajectory.csv: write failed (File too large); no plan files written"),
            std::string::npos)
      << r.output;
  ASSERT_TRUE(path_exists(dir)) << "the plan failed before writing";
  for (const char* file :
       {"waypoints.csv", "trajectory.csv", "polynomials.json", "tracking.csv", "report.json", "report.html"})
    EXPECT_FALSE(path_exists(dir + "/" + file)) << file;
  EXPECT_EQ(temporary_files_in(dir), "");
}

// report.json can be neither removed nor written (a folder in its place): refused after
// planning, when the stale files are removed, before anything is written.
TEST(PlanOutputs, AReportJsonThatCannotBeReplacedLeavesNoPlanFiles) {
  const std::string dir = fresh_out("plan_blocked_report");
  fs::create_directories(dir + "/report.json/kept");
  const Outcome r = run_limited("plan " + kScene + " --out " + dir + " --no-track");
  expect_rejected(r, {"cannot remove: Directory not empty [" + dir + "/report.json]; no plan files written"});
  for (const char* file : {"waypoints.csv", "trajectory.csv", "polynomials.json", "tracking.csv", "report.html"})
    EXPECT_FALSE(path_exists(dir + "/" + file)) << file;
  EXPECT_EQ(temporary_files_in(dir), "");
}

TEST(PlanOutputs, AnInfeasiblePlanReplacesAPreviousPlanConsistently) {
  // A feasible plan, then an infeasible one into the same folder: no file of the first is left
  // to be read as the second's, report.json holds the new verdict, and report DIR reads it.
  const std::string dir = fresh_out("plan_replaced");
  const Outcome good = run_limited("plan " + kScene + " --out " + dir + " --no-track");
  ASSERT_EQ(good.exit_code, 0) << good.output;
  ASSERT_TRUE(path_exists(dir + "/trajectory.csv"));
  const std::string weak = scene_variant("plan_weak.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 30.0]");
  const Outcome bad = run_limited("plan " + weak + " --out " + dir + " --no-track");
  ASSERT_EQ(bad.exit_code, 1) << bad.output;
  const json report = json::parse(read_text(dir + "/report.json"));
  EXPECT_FALSE(report["feasible"].get<bool>());
  EXPECT_EQ(report["stage"], "hover");
  EXPECT_EQ(report["scene"]["file"], weak);
  // The hovers are checked before any path search: not even waypoints.csv is this plan's.
  for (const char* stale : {"waypoints.csv", "trajectory.csv", "polynomials.json", "tracking.csv"})
    EXPECT_FALSE(path_exists(dir + "/" + stale)) << stale;
  EXPECT_TRUE(path_exists(dir + "/report.html"));
  EXPECT_EQ(temporary_files_in(dir), "");
  const Outcome regenerated = run_limited("report " + dir);
  EXPECT_EQ(regenerated.exit_code, 0) << regenerated.output;
  EXPECT_NE(read_text(dir + "/report.html").find("No trajectory was produced"), std::string::npos);
}

// =============================================================================================
// report DIR: report.json, trajectory.csv, tracking.csv

// A copy of a plan's folder with report.html removed, `edit` applied to it.
class ReportBadInput : public ::testing::Test {
 protected:
  // One plan (with tracking) per build of the binary, shared by the tests' processes: planned
  // into a folder of this process, then renamed into place (the first one there wins).
  static void SetUpTestSuite() {
    const auto built = fs::last_write_time(AMFLAT_EXECUTABLE).time_since_epoch().count();
    source_ = path_for("report_source_" + std::to_string(built));
    if (path_exists(source_ + "/report.json")) return;
    const std::string mine = source_ + "." + std::to_string(::getpid());
    fs::remove_all(mine);
    const Outcome r = run_limited("plan " + kScene + " --out " + mine);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::error_code error;
    fs::rename(mine, source_, error);
    if (error) fs::remove_all(mine);
  }

  static std::string copy(const std::string& tag) {
    const std::string dir = fresh_out("report_" + tag);
    fs::copy(source_, dir, fs::copy_options::recursive);
    fs::remove(dir + "/report.html");
    return dir;
  }
  static json report() { return json::parse(read_text(source_ + "/report.json")); }
  static Case with_file(const std::string& tag, const std::string& file, const std::string& bytes,
                        const std::vector<std::string>& mentions) {
    const std::string dir = copy(tag);
    fs::remove(dir + "/" + file);
    write_text(dir + "/" + file, bytes);
    return {tag, "report " + dir, dir + "/report.html", false, with_dir(dir, mentions)};
  }
  static Case with_report(const std::string& tag, const json& j, const std::vector<std::string>& mentions) {
    return with_file(tag, "report.json", j.dump(2), mentions);
  }
  // Mentions are written relative to the folder: "report.json: ..." is "DIR/report.json: ...".
  static std::vector<std::string> with_dir(const std::string& dir, const std::vector<std::string>& mentions) {
    std::vector<std::string> full;
    for (const std::string& m : mentions) full.push_back(dir + "/" + m);
    return full;
  }

  static std::string source_;
};
std::string ReportBadInput::source_;

TEST_F(ReportBadInput, TheFolderOrItsReportJsonMissingOrNotJson) {
  const std::string missing = missing_file("report_no_such_dir");
  const std::string file = write_file("report_dir_is_file", "x");
  std::vector<Case> cases = {
      {"no folder", "report " + missing, missing + "/report.html", false, {missing + "/report.json: cannot be read (no such file)"}},
      {"a file", "report " + file, "", false, {file + "/report.json: cannot be read"}},
  };
  const std::string text = read_text(source_ + "/report.json");
  const std::string no_report = copy("no_report_json");
  fs::remove(no_report + "/report.json");
  cases.push_back({"no report.json", "report " + no_report, no_report + "/report.html", false,
                   {no_report + "/report.json: cannot be read (no such file)"}});
  const std::string dir_report = copy("report_json_dir");
  fs::remove(dir_report + "/report.json");
  fs::create_directories(dir_report + "/report.json");
  cases.push_back({"report.json a folder", "report " + dir_report, dir_report + "/report.html", false,
                   {dir_report + "/report.json: is a directory, not a JSON report"}});
  cases.push_back(with_file("report_json_empty", "report.json", "", {"report.json: not a JSON report ("}));
  cases.push_back(with_file("report_json_garbage", "report.json", garbage(12, 3000), {"report.json:1:8: a NUL byte (offset 7): a binary file, not a JSON report"}));
  cases.push_back(with_file("report_json_half", "report.json", text.substr(0, text.size() / 2),
                            {"report.json: not a JSON report ([json.exception.parse_error.101]"}));
  cases.push_back(with_file("report_json_array", "report.json", "[1, 2]",
                            {"report.json: expected a JSON object (an amflat.plan report), got an array of 2 elements"}));
  expect_all_rejected(cases);
}

// A value nested a million deep is named by its type and size, not dumped (which recursed
// until the stack overflowed), at the top and in a field.
TEST_F(ReportBadInput, AReportJsonNestedAMillionDeep) {
  const std::size_t depth = 1000000;
  const std::string deep = std::string(depth, '[') + std::string(depth, ']');
  expect_all_rejected({
      with_file("report_json_deep", "report.json", deep,
                {"report.json: expected a JSON object (an amflat.plan report), got an array of 1 element"}),
      with_file("report_json_deep_schema", "report.json", "{\"schema\": " + deep + "}",
                {"report.json: schema: expected \"amflat.plan\", got an array of 1 element"}),
  });
}

TEST_F(ReportBadInput, AReportJsonOfAnotherSchemaOrVersionOrWithWrongFields) {
  const json base = report();
  auto edited = [&](const std::function<void(json&)>& edit) {
    json j = base;
    edit(j);
    return j;
  };
  const std::string missing_scene = missing_file("report_no_such_scene.yaml");
  expect_all_rejected({
      with_report("schema", edited([](json& j) { j["schema"] = "amflat.tracking"; }),
                  {"report.json: schema: expected \"amflat.plan\", got \"amflat.tracking\""}),
      with_report("no_schema", edited([](json& j) { j.erase("schema"); }),
                  {"report.json: schema: expected \"amflat.plan\", got nothing"}),
      with_report("version", edited([](json& j) { j["version"] = 2; }),
                  {"report.json: version: expected 1 (the version this amflat reads), got 2"}),
      with_report("mode", edited([](json& j) { j["mode"] = "simulate"; }),
                  {"report.json: mode: expected \"plan\" or \"verify\", got \"simulate\""}),
      with_report("scene_text", edited([](json& j) { j["scene"] = "x"; }), {"report.json: scene: expected object, got \"x\""}),
      with_report("scene_file_number", edited([](json& j) { j["scene"]["file"] = 3; }),
                  {"report.json: scene.file: expected the scene file's path, got 3"}),
      with_report("scene_file_missing", edited([&](json& j) { j["scene"]["file"] = missing_scene; }),
                  {"report.json: scene.file: " + missing_scene + ": cannot open the file (No such file or directory)"}),
      with_report("feasible", edited([](json& j) { j.erase("feasible"); }), {"report.json: feasible: required field is missing"}),
      with_report("duration", edited([](json& j) { j["duration_s"] = "long"; }),
                  {"report.json: duration_s: expected a number or null, got \"long\""}),
      with_report("times", edited([](json& j) { j["times_s"]["total"] = "x"; }),
                  {"report.json: times_s.total: expected a number, got \"x\""}),
      with_report("times_no_total", edited([](json& j) { j["times_s"].erase("total"); }),
                  {"report.json: times_s.total: required field is missing"}),
      with_report("times_no_audit", edited([](json& j) { j["times_s"].erase("audit"); }),
                  {"report.json: times_s.audit: required field is missing"}),
      with_report("times_empty", edited([](json& j) { j["times_s"] = json::object(); }),
                  {"report.json: times_s.waypoints: required field is missing"}),
      with_report("converged_text", edited([](json& j) { j["stages"]["optimization"]["converged"] = "yes"; }),
                  {"report.json: stages.optimization.converged: expected boolean, got \"yes\""}),
      with_report("robot_dof_huge", edited([](json& j) { j["robot"]["dof"] = 1e300; }),
                  {"report.json: robot.dof: expected a whole number of joints from 0 to 8, got 1e+300"}),
      with_report("robot_dof_fraction", edited([](json& j) { j["robot"]["dof"] = 1.5; }),
                  {"report.json: robot.dof: expected a whole number of joints from 0 to 8, got 1.5"}),
      with_report("robot_dof_negative", edited([](json& j) { j["robot"]["dof"] = -1; }),
                  {"report.json: robot.dof: expected a whole number of joints from 0 to 8, got -1"}),
      with_report("robot_dof_missing", edited([](json& j) { j["robot"].erase("dof"); }),
                  {"report.json: robot.dof: required field is missing"}),
      with_report("findings_nested", edited([](json& j) { j["findings"] = {{1, 2, 3}}; }),
                  {"report.json: findings[0]: expected a text, got an array of 3 elements"}),
      with_report("constraints", edited([](json& j) { j["constraints"] = 5; }),
                  {"report.json: constraints: expected array, got 5"}),
      with_report("constraint_margin", edited([](json& j) { j["constraints"][0]["margin"] = "x"; }),
                  {"report.json: constraints[0].margin: expected a number or null, got \"x\""}),
      with_report("findings", edited([](json& j) { j["findings"] = {1, 2}; }),
                  {"report.json: findings[0]: expected a text, got 1"}),
      with_report("stages_tracking", edited([](json& j) { j["stages"]["tracking"] = 1; }),
                  {"report.json: stages.tracking: expected an object, got 1"}),
      with_report("stage_status", edited([](json& j) { j["stages"]["hover"].erase("status"); }),
                  {"report.json: stages.hover.status: required field is missing"}),
      with_report("robot_hover_thrust", edited([](json& j) { j["robot"]["hover_thrust_max_payload_N"] = "x"; }),
                  {"report.json: robot.hover_thrust_max_payload_N: expected number, got \"x\""}),
  });
}

TEST_F(ReportBadInput, ATrajectoryCsvMissingOrDamaged) {
  const std::string text = read_text(source_ + "/trajectory.csv");
  CsvText trajectory = CsvText::load(source_ + "/trajectory.csv");
  const std::string no_trajectory = copy("trajectory_missing");
  fs::remove(no_trajectory + "/trajectory.csv");
  const std::string dir_trajectory = copy("trajectory_dir");
  fs::remove(dir_trajectory + "/trajectory.csv");
  fs::create_directories(dir_trajectory + "/trajectory.csv");
  expect_all_rejected({
      {"missing", "report " + no_trajectory, no_trajectory + "/report.html", false,
       {no_trajectory + "/trajectory.csv: missing (" + no_trajectory + "/report.json has a trajectory, duration_s"}},
      {"a folder", "report " + dir_trajectory, dir_trajectory + "/report.html", false,
       {dir_trajectory + "/trajectory.csv: is a directory, not a CSV file"}},
      with_file("trajectory_empty", "trajectory.csv", "", {"trajectory.csv: empty file (expected a header row)"}),
      with_file("trajectory_header", "trajectory.csv", CsvText(trajectory).keep_rows(0).text(),
                {"trajectory.csv: no samples (only a header)"}),
      with_file("trajectory_garbage", "trajectory.csv", garbage(13, 3000), {"trajectory.csv:"}),
      with_file("trajectory_truncated", "trajectory.csv", cut_in_line(text, 40), {"trajectory.csv:40: row has "}),
      with_file("trajectory_nan", "trajectory.csv", CsvText(trajectory).set(9, "thrust", "nan").text(),
                {"trajectory.csv:11: column 'thrust': expected a finite number, got 'nan'"}),
      with_file("trajectory_uneven", "trajectory.csv", CsvText(trajectory).set(9, "t", "0.0451").text(),
                {"trajectory.csv:11: column 't': samples must be uniformly spaced"}),
      with_file("trajectory_no_yaw", "trajectory.csv", CsvText(trajectory).drop_column("yaw").text(),
                {"trajectory.csv:1: missing column 'yaw'"}),
  });
}

TEST_F(ReportBadInput, ATrackingCsvMissingOrDamaged) {
  const std::string text = read_text(source_ + "/tracking.csv");
  CsvText tracking = CsvText::load(source_ + "/tracking.csv");
  const std::string no_tracking = copy("tracking_missing");
  fs::remove(no_tracking + "/tracking.csv");
  expect_all_rejected({
      {"missing", "report " + no_tracking, no_tracking + "/report.html", false,
       {no_tracking + "/tracking.csv: missing (" + no_tracking + "/report.json has a tracking run, stages.tracking)"}},
      with_file("tracking_empty", "tracking.csv", "", {"tracking.csv: empty file (expected a header row)"}),
      with_file("tracking_header", "tracking.csv", CsvText(tracking).keep_rows(0).text(),
                {"tracking.csv: no samples (only a header)"}),
      with_file("tracking_truncated", "tracking.csv", cut_in_line(text, 30), {"tracking.csv:30: row has "}),
      with_file("tracking_no_e_cx", "tracking.csv", CsvText(tracking).drop_column("e_cx").text(),
                {"tracking.csv:1: missing column 'e_cx'"}),
      with_file("tracking_inf", "tracking.csv", CsvText(tracking).set(3, "e_yaw", "inf").text(),
                {"tracking.csv:5: column 'e_yaw': expected a finite number, got 'inf'"}),
      with_file("tracking_back", "tracking.csv", CsvText(tracking).set(3, "t", "0").text(),
                {"tracking.csv:5: column 't': times must increase"}),
  });
}

TEST_F(ReportBadInput, AFailureKeepsTheOldReportHtmlAndLeavesNoTemporaryFile) {
  const std::string dir = copy("keeps_old_html");
  write_text(dir + "/report.html", "the previous page");
  write_text(dir + "/tracking.csv", "");
  const Outcome r = run_limited("report " + dir);
  expect_rejected(r, {dir + "/tracking.csv: empty file"});
  EXPECT_EQ(read_text(dir + "/report.html"), "the previous page");

  const std::string blocked = copy("html_is_dir");
  fs::create_directories(blocked + "/report.html");
  const Outcome b = run_limited("report " + blocked);
  expect_rejected(b, {blocked + "/report.html: is a directory; amflat writes only regular files, character devices and FIFOs"});
  EXPECT_EQ(temporary_files_in(blocked), "");
}

// (Once a bug, found by these tests and fixed:) report DIR crashed (SIGSEGV) on a trajectory.csv
// with a header and no rows; accepted a report.json of another schema or version, a missing or
// damaged tracking.csv (drawn without it), a non-uniform trajectory.csv; and for a report.json
// with a field of the wrong type printed nlohmann's "[json.exception.type_error.302] type must be
// string, but is number" without naming the file or the field.

// =============================================================================================
// batch SCENES... --out DIR

Case batch_case(const std::string& tag, const std::string& arguments, const std::vector<std::string>& mentions) {
  const std::string out = fresh_out("batch_" + tag);
  return {tag, "batch " + arguments + " --out " + out, out, true, mentions};
}

TEST(BatchBadInput, PathsWithoutScenesAndOptionsOutOfRange) {
  const std::string no_yaml = make_directory("batch_no_yaml");
  write_text(no_yaml + "/notes.txt", "not a scene");
  fs::create_directories(no_yaml + "/folder.yaml");  // a folder, not a scene file
  const std::string missing = missing_file("batch_no_such_scenes");
  const std::string one = kScene;
  std::vector<Case> cases = {
      batch_case("no_yaml", no_yaml, {"no scene files (*.yaml) in " + no_yaml}),
      batch_case("missing", missing, {missing + ": no such file or folder"}),
      batch_case("missing_among_good", one + " " + missing, {missing + ": no such file or folder"}),
  };
  const std::vector<std::pair<std::string, std::string>> options = {
      {"--shard 0/2", "--shard: expected I/N with 1 <= I <= N (e.g. 2/4), got '0/2'"},
      {"--shard 3/2", "--shard: expected I/N with 1 <= I <= N (e.g. 2/4), got '3/2'"},
      {"--shard 1/0", "--shard: expected I/N with 1 <= I <= N (e.g. 2/4), got '1/0'"},
      {"--shard half", "--shard: expected I/N with 1 <= I <= N (e.g. 2/4), got 'half'"},
      {"--jobs 0", "--jobs: must be a whole number in [1, 1024], got '0'"},
      {"--jobs -2", "--jobs: must be a whole number in [1, 1024], got '-2'"},
      {"--jobs 1.5", "--jobs: must be a whole number in [1, 1024], got '1.5'"},
      {"--jobs 100000", "--jobs: must be a whole number in [1, 1024], got '100000'"},
      {"--timeout -1", "--timeout: must be a finite number in (0, inf) s, got '-1'"},
      {"--timeout 0", "--timeout: must be a finite number in (0, inf) s, got '0'"},
      {"--timeout nan", "--timeout: must be a finite number in (0, inf) s, got 'nan'"},
      {"--timeout inf", "--timeout: must be a finite number in (0, inf) s, got 'inf'"},
      {"--planner-time-limit nan", "--planner-time-limit: must be a finite number in (0, 3600] s, got 'nan'"},
      {"--planner-time-limit 0", "--planner-time-limit: must be a finite number in (0, 3600] s, got '0'"},
      {"--seed 0", "--seed: must be a whole number in [1, 4294967295], got '0'"},
  };
  for (const auto& [option, message] : options)
    cases.push_back(batch_case("opt_" + std::to_string(cases.size()), one + " " + option, {message}));
  const std::string file = write_file("batch_out_is_file", "x");
  cases.push_back({"--out a file", "batch " + one + " --out " + file, "", false, {"--out " + file + ": "}});
  for (const Outcome& o : expect_all_rejected(cases)) EXPECT_LT(o.seconds, 5.0);
  EXPECT_EQ(read_text(file), "x");
}

// (Once a bug, found by this test and fixed:) --planner-time-limit nan was forwarded to every
// plan, each failing with exit 2: the batch exited 1 with every scene an error; --jobs 0 and
// --timeout -1 were refused with CLI11's "Value 0 not in range 0.000000 to 1797693134862315...".

TEST(BatchBadInput, ScenesThatDoNotLoadAreReportedPerSceneInTheSummary) {
  // Not bad input for the batch (README: exit 1, stage `error`): every scene is named with its
  // problem in summary.csv and on stderr, and none is planned.
  const std::string folder = make_directory("batch_bad_scenes");
  write_text(folder + "/empty.yaml", "");
  std::ofstream(folder + "/garbage.yaml", std::ios::binary) << garbage(14, 2000);
  write_text(folder + "/unknown.yaml", read_text(kScene).replace(read_text(kScene).find("tilt_max"), 8, "tilt_maks"));
  const std::string out = fresh_out("batch_bad_scenes_out");
  const Outcome r = run_limited("batch " + folder + " --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_LT(r.seconds, 5.0);
  const std::string summary = read_text(out + "/summary.csv");
  for (const std::string& expected :
       {std::string("empty,"), folder + "/empty.yaml: the file is empty", folder + "/garbage.yaml:",
        folder + "/unknown.yaml:18:5: robot.limits.tilt_maks: unknown field"}) {
    EXPECT_NE(summary.find(expected), std::string::npos) << expected << " in\n" << summary;
    EXPECT_NE(r.output.find(expected == "empty," ? "empty (" : expected), std::string::npos) << expected << " in\n" << r.output;
  }
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 4) << summary;
  EXPECT_EQ(summary.find(",true,"), std::string::npos) << summary;
  for (const char* name : {"empty", "garbage", "unknown"}) EXPECT_FALSE(path_exists(out + "/" + name + "/report.json")) << name;
  EXPECT_EQ(temporary_files_in(out), "");

  const Outcome expect = run_limited("batch " + folder + " --out " + out + " --check-expect");
  EXPECT_EQ(expect.exit_code, 1) << expect.output;
  EXPECT_NE(expect.output.find("mismatch: empty (" + folder + "/empty.yaml): the scene does not load"), std::string::npos)
      << expect.output;
}

}  // namespace
}  // namespace amflat
