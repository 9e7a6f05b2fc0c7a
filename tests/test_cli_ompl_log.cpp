// `amflat batch --ompl-log`: the log turned into a Planner Arena database by Debian's
// ompl_benchmark_statistics (package ompl-demos; skipped without it), read back with python3's
// sqlite3 and compared with the batch's summary.csv: one run per scene, solved, time,
// trajectory duration, optimization time and the verdict.
#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

namespace amflat {
namespace {

using namespace amflat::testing;
namespace fs = std::filesystem;

const char* const kScript = "/usr/bin/ompl_benchmark_statistics";

// summary.csv's rows as header -> cell maps.
std::vector<std::map<std::string, std::string>> summary_rows(const std::string& dir) {
  const std::vector<std::vector<std::string>> records = parse_csv(read_text(dir + "/summary.csv"));
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t r = 1; r < records.size(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < records[0].size() && c < records[r].size(); ++c) row[records[0][c]] = records[r][c];
    rows.push_back(row);
  }
  return rows;
}

// One line per row of the query, its cells separated by '|' (reals by repr: round-trippable).
std::vector<std::vector<std::string>> query(const std::string& db, const std::string& sql) {
  const CommandResult r = run_shell("/usr/bin/python3 -c \"import sqlite3, sys; c = sqlite3.connect(sys.argv[1]); "
                                    "[print('|'.join('' if v is None else repr(v) for v in row)) for row in "
                                    "c.execute(sys.argv[2])]\" '" + db + "' '" + sql + "'");
  EXPECT_EQ(r.exit_code, 0) << sql << "\n" << r.output;
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> cells;
    std::istringstream in(line + "|");
    for (std::string cell; std::getline(in, cell, '|');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::string unquoted(const std::string& repr) {
  return repr.size() >= 2 && repr.front() == '\'' ? repr.substr(1, repr.size() - 2) : repr;
}

// Both empty (no value), or the same double.
void expect_same_number(const std::string& db_value, const std::string& csv_value, const std::string& what) {
  if (csv_value.empty()) {
    EXPECT_EQ(db_value, "") << what;
    return;
  }
  ASSERT_FALSE(db_value.empty()) << what;
  EXPECT_EQ(std::strtod(db_value.c_str(), nullptr), std::strtod(csv_value.c_str(), nullptr)) << what;
}

TEST(CliOmplLog, PlannerArenaDatabaseHoldsTheBatchsRuns) {
  if (!fs::exists(kScript)) GTEST_SKIP() << kScript << " is missing (Debian package ompl-demos; tools/install-deps --test)";
  const std::string work = temp("ompl_log");
  fs::remove_all(work);
  fs::create_directories(work + "/scenes");
  fs::copy(scene("quad_k0.yaml"), work + "/scenes/quad_k0.yaml");
  fs::copy(variant("ompl_weak.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 20.0]"), work + "/scenes/weak.yaml");
  write_text(work + "/scenes/broken.yaml", "robot: [\n");
  const std::string log = work + "/runs.log", db = work + "/runs.db";
  const CommandResult r = run_amflat("batch " + work + "/scenes --out " + work + "/out --no-track --jobs 2 --ompl-log " + log);
  ASSERT_EQ(r.exit_code, 1) << r.output;  // weak and broken are not feasible
  const CommandResult script = run_shell(std::string(kScript) + " " + log + " -d " + db);
  ASSERT_EQ(script.exit_code, 0) << script.output;

  const auto summary = summary_rows(work + "/out");
  ASSERT_EQ(summary.size(), 3u);
  const auto runs = query(db, "SELECT scene, solved, time, trajectory_duration, optimization_time, verdict, "
                              "waypoints_solved FROM runs ORDER BY id");
  ASSERT_EQ(runs.size(), 3u);
  const std::map<std::string, std::string> verdict_code = {{"feasible", "0"}, {"hover", "1"}, {"error", "4"}};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& row = summary[i];
    const std::string name = row.at("scene");
    ASSERT_EQ(runs[i].size(), 7u) << name;
    EXPECT_EQ(unquoted(runs[i][0]), name);
    EXPECT_EQ(runs[i][1], row.at("feasible") == "true" ? "1" : "0") << name;
    expect_same_number(runs[i][2], row.at("total_time_s"), name + " time");
    expect_same_number(runs[i][3], row.at("trajectory_duration_s"), name + " trajectory duration");
    expect_same_number(runs[i][4], row.at("optimization_time_s"), name + " optimization time");
    EXPECT_EQ(runs[i][5], verdict_code.at(row.at("feasible") == "true" ? "feasible" : row.at("stage"))) << name;
  }
  EXPECT_EQ(unquoted(runs[0][0]), "broken");
  EXPECT_EQ(runs[1][6], "1");  // quad_k0's waypoints were solved
  EXPECT_GT(std::strtod(runs[1][3].c_str(), nullptr), 1.0);
  const auto experiment = query(db, "SELECT name, runcount, version FROM experiments");
  ASSERT_EQ(experiment.size(), 1u);
  EXPECT_EQ(experiment[0], (std::vector<std::string>{"'out'", "3", "'OMPL 1.5.2'"}));
  const auto planners = query(db, "SELECT name FROM plannerConfigs");
  EXPECT_EQ(planners, (std::vector<std::vector<std::string>>{{"'amflat plan rrtconnect'"}}));
  // Planner Arena's own view: the share solved and the mean time.
  const auto best = query(db, "SELECT avg_solved, avg_total_time FROM bestPlannerConfigs");
  ASSERT_EQ(best.size(), 1u);
  ASSERT_EQ(best[0].size(), 2u);
  EXPECT_NEAR(std::strtod(best[0][0].c_str(), nullptr), 1.0 / 3.0, 1e-15);
  double mean = 0.0, timed = 0.0;  // SQL's AVG skips the NULL of the scene that was not run
  for (const auto& row : summary)
    if (!row.at("total_time_s").empty()) mean += std::strtod(row.at("total_time_s").c_str(), nullptr), timed += 1.0;
  ASSERT_EQ(timed, 2.0);
  mean /= timed;
  EXPECT_NEAR(std::strtod(best[0][1].c_str(), nullptr), mean, 1e-12 * mean);
}

TEST(CliOmplLog, UnwritableLogFailsBeforeAnyPlan) {
  const std::string out = temp("ompl_log_bad");
  fs::remove_all(out);
  const CommandResult r = run_amflat("batch " + scene("quad_k0.yaml") + " --out " + out + " --ompl-log " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("error: --ompl-log " + out), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out + "/quad_k0/plan.log"));
}

}  // namespace
}  // namespace amflat
