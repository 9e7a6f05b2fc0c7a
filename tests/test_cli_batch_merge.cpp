// `amflat batch-merge`: two shards of one batch merged give the unsharded batch's rows in its
// order, one batch.json of the whole set and one OMPL log of all runs; a scene missing or
// present twice, a folder that is no batch's and shards of other sets exit 2 naming them.
#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace amflat {
namespace {

using namespace amflat::testing;
namespace fs = std::filesystem;

// Three fast scenes: feasible, infeasible at the hover, not loading.
std::string scene_set(const std::string& name) {
  const std::string dir = temp(name + "/scenes");
  fs::remove_all(temp(name));
  fs::create_directories(dir);
  fs::copy(scene("quad_k0.yaml"), dir + "/quad_k0.yaml");
  fs::copy(variant(name + "_weak.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 20.0]"), dir + "/weak.yaml");
  write_text(dir + "/broken.yaml", "robot: [\n");
  return dir;
}

std::vector<std::string> data_rows(const std::string& summary) {
  std::vector<std::vector<std::string>> records = parse_csv(read_text(summary));
  std::vector<std::string> names;
  for (std::size_t r = 1; r < records.size(); ++r) names.push_back(records[r][0] + "," + records[r][2] + "," + records[r][3]);
  return names;
}

TEST(CliBatchMerge, ShardsMergeIntoTheWholeSet) {
  const std::string scenes = scene_set("merge"), base = temp("merge");
  for (int i = 1; i <= 2; ++i) {
    const std::string n = std::to_string(i);
    const CommandResult r = run_amflat("batch " + scenes + " --no-track --shard " + n + "/2 --out " + base + "/shard_" + n +
                                       " --ompl-log " + base + "/shard_" + n + ".log");
    ASSERT_NE(r.exit_code, 2) << r.output;
  }
  const CommandResult m = run_amflat("batch-merge " + base + "/shard_2 " + base + "/shard_1 --out " + base + "/all --ompl-log " +
                                     base + "/all.log");
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_NE(m.output.find("3 scenes: 1 feasible, 1 infeasible, 1 without a verdict"), std::string::npos) << m.output;
  EXPECT_EQ(data_rows(base + "/all/summary.csv"),
            (std::vector<std::string>{"broken,false,error", "quad_k0,true,", "weak,false,hover"}));
  // The shards' own rows, unchanged (shard 1 holds broken and weak, shard 2 quad_k0).
  const std::string all = read_text(base + "/all/summary.csv"), one = read_text(base + "/shard_1/summary.csv"),
                    two = read_text(base + "/shard_2/summary.csv");
  for (const std::string& shard : {one, two}) {
    std::size_t line_end = shard.find('\n');
    for (std::size_t start = line_end + 1; start < shard.size(); start = line_end + 1) {
      line_end = shard.find('\n', start);
      EXPECT_NE(all.find(shard.substr(start, line_end - start + 1)), std::string::npos) << shard.substr(start, line_end - start);
    }
  }
  EXPECT_NE(read_text(base + "/all/batch.json").find("\"count\": 1"), std::string::npos);
  const std::string log = read_text(base + "/all.log");
  EXPECT_NE(log.find("\n3 runs per planner\n"), std::string::npos) << log;
  EXPECT_NE(log.find("\n3 runs\n"), std::string::npos) << log;
  EXPECT_LT(log.find("; broken; "), log.find("; quad_k0; "));
  EXPECT_LT(log.find("; quad_k0; "), log.find("; weak; "));
  if (fs::exists("/usr/bin/ompl_benchmark_statistics")) {
    const CommandResult s = run_shell("/usr/bin/ompl_benchmark_statistics " + base + "/all.log -d " + base + "/all.db");
    EXPECT_EQ(s.exit_code, 0) << s.output;
  }
  // The merged folder merges again (as a shard 1/1 of the same set).
  EXPECT_EQ(run_amflat("batch-merge " + base + "/all --out " + base + "/again").exit_code, 0);
  EXPECT_EQ(read_text(base + "/again/summary.csv"), all);
}

TEST(CliBatchMerge, MissingOrRepeatedScenesExitTwoNamingThem) {
  const std::string scenes = scene_set("merge_bad"), base = temp("merge_bad");
  for (int i = 1; i <= 2; ++i) {
    const std::string n = std::to_string(i);
    ASSERT_NE(run_amflat("batch " + scenes + " --no-track --shard " + n + "/2 --out " + base + "/shard_" + n).exit_code, 2);
  }
  CommandResult r = run_amflat("batch-merge " + base + "/shard_1 --out " + base + "/all");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("scene quad_k0 (" + scenes + "/quad_k0.yaml) is missing: in none of the shards given (1/2)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(exists(base + "/all/summary.csv"));
  r = run_amflat("batch-merge " + base + "/shard_1 " + base + "/shard_2 " + base + "/shard_1 --out " + base + "/all");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("scene broken is present twice: in " + base + "/shard_1 and in " + base + "/shard_1"),
            std::string::npos)
      << r.output;
  r = run_amflat("batch-merge " + base + "/shard_1 " + base + "/shard_2 --out " + base + "/all --ompl-log " + base + "/all.log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(base + "/shard_1: its batch ran without --ompl-log"), std::string::npos) << r.output;
  r = run_amflat("batch-merge " + base + "/shard_1 " + scenes + " --out " + base + "/all");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(scenes + "/batch.json: missing"), std::string::npos) << r.output;
  // A shard of another set: quad_k0 planned alone.
  ASSERT_EQ(run_amflat("batch " + scenes + "/quad_k0.yaml --no-track --out " + base + "/other").exit_code, 0);
  r = run_amflat("batch-merge " + base + "/shard_1 " + base + "/other --out " + base + "/all");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(base + "/other/batch.json: another scene set"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(base + "/all/summary.csv"));
}

}  // namespace
}  // namespace amflat
