// `amflat waypoints` end to end: the waypoint file, exit codes and messages.
#include "amflat/io/csv.hpp"
#include "cli_helpers.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

using namespace amflat::testing;

TEST(CliWaypoints, PaperSceneLegsRunFromStartThroughTheViaPointToTheGoal) {
  const std::string out = temp("waypoints.csv");
  const CommandResult r = run_amflat("waypoints " + scene("paper_delivery.yaml") + " --out " + out + " --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("leg 0: solved"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("min clearance"), std::string::npos);
  const CsvTable t = read_csv(out);
  ASSERT_EQ(t.header, (std::vector<std::string>{"leg", "x", "y", "z", "yaw", "q1", "q2"}));
  ASSERT_GE(t.rows.size(), 3u);
  EXPECT_EQ(t.rows.front(), (std::vector<double>{0, 0, 0, 1, 0, -1.2, 0.6}));
  EXPECT_EQ(t.rows.back(), (std::vector<double>{1, 3, 3, 1.2, 1, -1.2, 0.6}));
  // The via point (1, 1, 1.5) ends leg 0.
  bool via = false;
  for (const auto& row : t.rows) via |= row[0] == 0 && row[1] == 1 && row[2] == 1 && row[3] == 1.5;
  EXPECT_TRUE(via);
  // Full precision and repeatable: the same seed writes the same bytes.
  const std::string again = temp("waypoints_again.csv");
  ASSERT_EQ(run_amflat("waypoints " + scene("paper_delivery.yaml") + " --out " + again + " --seed 3").exit_code, 0);
  EXPECT_EQ(read_text(out), read_text(again));
}

TEST(CliWaypoints, ATaskPointInAnObstacleIsBadInputNamingBoth) {
  const std::string path = variant("start_in_box.yaml", "start: {xyz: [0, 0, 1]", "start: {xyz: [2, 0, 1]");
  const std::string out = temp("waypoints_bad.csv");
  std::remove(out.c_str());
  const CommandResult r = run_amflat("waypoints " + path + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("task.start"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("obstacle 0 (box at (2, 0, 1))"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("in collision"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));
}

TEST(CliWaypoints, NoPathIsExitOneWithTheLegNamed) {
  // The goal boxed in by four walls, a floor and a roof (clear of the goal itself).
  std::string text = read_text(scene("paper_delivery.yaml"));
  const std::string from = "  obstacles:\n";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.insert(at + from.size(),
              "    - {type: box, size: [2, 0.1, 2], xyz: [3, 2.2, 1.2]}\n"
              "    - {type: box, size: [2, 0.1, 2], xyz: [3, 3.8, 1.2]}\n"
              "    - {type: box, size: [0.1, 2, 2], xyz: [2.2, 3, 1.2]}\n"
              "    - {type: box, size: [0.1, 2, 2], xyz: [3.8, 3, 1.2]}\n"
              "    - {type: box, size: [2, 2, 0.1], xyz: [3, 3, 2.25]}\n"
              "    - {type: box, size: [2, 2, 0.1], xyz: [3, 3, 0.15]}\n");
  const std::string path = temp("goal_boxed.yaml");
  write_text(path, text);
  const std::string out = temp("waypoints_none.csv");
  std::remove(out.c_str());
  const CommandResult r = run_amflat("waypoints " + path + " --out " + out + " --time-limit 0.5");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("leg 1 (task.via[0] to task.goal): no collision-free path found before the time cap of 0.5 s"),
            std::string::npos)
      << r.output;
  // Within the iteration budget (the deterministic one), named as such.
  const CommandResult budget = run_amflat("waypoints " + path + " --out " + out + " --iterations 300");
  EXPECT_EQ(budget.exit_code, 1) << budget.output;
  EXPECT_NE(budget.output.find("leg 1 (task.via[0] to task.goal): no collision-free path found in 300 iterations"),
            std::string::npos)
      << budget.output;
  EXPECT_FALSE(exists(out));
}

TEST(CliWaypoints, BadOptionsAreRejected) {
  EXPECT_EQ(run_amflat("waypoints " + scene("paper_delivery.yaml") + " --out " + temp("w.csv") + " --planner astar")
                .exit_code,
            2);
  EXPECT_EQ(run_amflat("waypoints " + scene("paper_delivery.yaml") + " --out " + temp("w.csv") + " --time-limit 0")
                .exit_code,
            2);
  EXPECT_EQ(run_amflat("waypoints " + scene("no_such.yaml") + " --out " + temp("w.csv")).exit_code, 2);
}

}  // namespace
}  // namespace amflat
