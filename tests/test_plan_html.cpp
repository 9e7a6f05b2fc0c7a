// report.html: a well-formed, self-contained page whose tables and plots carry the plan's
// figures; `amflat report DIR` regenerates it byte for byte.
#include "cli_helpers.hpp"
#include "xml_test_helpers.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace amflat {
namespace {

using namespace amflat::testing;

std::string all_text(const tinyxml2::XMLElement* e) {
  std::string text = e->GetText() ? e->GetText() : "";
  for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) text += " " + all_text(c);
  return text;
}

TEST(PlanHtml, ThePageHoldsTheVerdictTheMarginsAndThePlots) {
  const std::string dir = temp("plan_html");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir).exit_code, 0);
  const std::string html = read_text(dir + "/report.html");
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/"));  // namespaces only: nothing to fetch
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  const auto doc = parse(html);
  const tinyxml2::XMLElement* root = doc->RootElement();
  EXPECT_STREQ(root->Name(), "html");
  EXPECT_EQ(find_all(root, "svg").size(), 4u);  // scene views, limits, clearance and tracking, robustness
  EXPECT_EQ(find_all(root, "p", "verdict ok").size(), 1u);
  // One table row per constraint of report.json, plus the header.
  const nlohmann::json report = nlohmann::json::parse(read_text(dir + "/report.json"));
  const auto tables = find_all(root, "table");
  ASSERT_EQ(tables.size(), 4u);  // summary, stages, constraints, the trials' worst limit usage
  EXPECT_EQ(find_all(tables[1], "tr").size(), 8u);  // waypoints, hover, optimization, collision, audit, tracking, robustness
  EXPECT_TRUE(find_all(tables[1], "tr", "bad").empty());
  EXPECT_EQ(find_all(tables[2], "tr").size(), report["constraints"].size() + 1);
  const std::string text = all_text(root);
  for (const char* title : {"thrust", "tilt", "base torque tau_y", "joint 2 torque", "joint 1 angle",
                            "clearance to the obstacles", "CoM tracking error"})
    EXPECT_NE(text.find(title), std::string::npos) << title;
  // Regenerated from the files: the same bytes.
  std::filesystem::remove(dir + "/report.html");
  const CommandResult r = run_amflat("report " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(dir + "/report.html"), html);
}

TEST(PlanHtml, AnInfeasiblePlanMarksTheStageThatDecidedAndTheStagesThatDidNotRun) {
  const std::string path = variant("plan_html_weak_thrust.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 30.0]");
  const std::string dir = temp("plan_html_weak_thrust");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + path + " --out " + dir).exit_code, 1);
  const auto doc = parse(read_text(dir + "/report.html"));
  const tinyxml2::XMLElement* root = doc->RootElement();
  EXPECT_EQ(find_all(root, "p", "verdict bad").size(), 1u);
  const auto tables = find_all(root, "table");
  ASSERT_EQ(tables.size(), 2u);  // no constraints table: nothing was audited
  const auto bad = find_all(tables[1], "tr", "bad");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(all_text(bad[0]).find("hover failed"), std::string::npos) << all_text(bad[0]);
  std::size_t not_run = 0;
  for (const auto* row : find_all(tables[1], "tr")) not_run += all_text(row).find("not_run") != std::string::npos;
  EXPECT_EQ(not_run, 6u);  // waypoints, optimization, collision, audit, tracking, robustness
}

// A plan that stops before a trajectory shows the scene with its task points and the
// waypoints the planner found (faint robots on their path), and the verdict names the place.
TEST(PlanHtml, AFailedPlanShowsTheSceneTheWaypointsAndTheReason) {
  std::string slow;
  {
    std::string text = read_text(scene("paper_delivery.yaml"));
    for (std::size_t at; (at = text.find("dq: 4.0")) != std::string::npos;) text.replace(at, 7, "dq: 0.002");
    slow = temp("plan_html_slow_joints.yaml");
    write_text(slow, text.substr(0, text.find("\nexpect:")) + "\n");
  }
  const std::string dir = temp("plan_html_slow_joints");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + slow + " --out " + dir + " --trials 0").exit_code, 1);
  const auto doc = parse(read_text(dir + "/report.html"));
  const tinyxml2::XMLElement* root = doc->RootElement();
  EXPECT_EQ(find_all(root, "p", "verdict bad").size(), 1u);
  EXPECT_NE(all_text(root).find("dq1: reaches"), std::string::npos);
  EXPECT_NE(all_text(root).find("on leg 1 (task.start to task.via[0])"), std::string::npos);
  const auto svgs = find_all(root, "svg");
  ASSERT_EQ(svgs.size(), 1u);
  EXPECT_NE(all_text(root).find("Scene, task points and waypoints"), std::string::npos);
  // Per view: the 3 waypoints of waypoints.csv and the 3 task points, and one base path.
  EXPECT_EQ(find_all(svgs[0], "g", "robot").size(), 2u * (3u + 3u));
  EXPECT_EQ(find_all(svgs[0], "polyline", "base-path").size(), 2u);
  // Without waypoints (no path through the wall), the scene and the task points only.
  const std::string blocked = temp("plan_html_blocked");
  std::filesystem::remove_all(blocked);
  ASSERT_EQ(run_amflat("plan " + scene("blocked.yaml") + " --out " + blocked + " --trials 0").exit_code, 1);
  const auto blocked_doc = parse(read_text(blocked + "/report.html"));
  const auto blocked_svgs = find_all(blocked_doc->RootElement(), "svg");
  ASSERT_EQ(blocked_svgs.size(), 1u);
  EXPECT_EQ(find_all(blocked_svgs[0], "polyline", "base-path").size(), 0u);
  EXPECT_NE(all_text(blocked_doc->RootElement()).find("Scene and task points"), std::string::npos);
}

TEST(PlanHtml, AFolderWithoutAReportIsBadInput) {
  const std::string dir = temp("plan_html_empty");
  std::filesystem::create_directories(dir);
  const CommandResult r = run_amflat("report " + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("report.json"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace amflat
