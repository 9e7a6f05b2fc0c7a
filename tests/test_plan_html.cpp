// report.html: a well-formed, self-contained page whose tables and plots carry the plan's
// figures; `amflat report DIR` regenerates it byte for byte.
#include "cli_helpers.hpp"
#include "xml_test_helpers.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace amflat {
namespace {

using namespace amflat::testing;

std::string all_text(const tinyxml2::XMLElement* e) {
  std::string text = e->GetText() ? e->GetText() : "";
  for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) text += " " + all_text(c);
  return text;
}

double number_attr(const tinyxml2::XMLElement* e, const char* name) {
  const char* value = e->Attribute(name);
  EXPECT_NE(value, nullptr) << name;
  return value ? std::strtod(value, nullptr) : std::nan("");
}

// A panel's axis: pixels to values through its first and last tick labels.
struct PanelAxis {
  double px0 = 0, v0 = 0, px1 = 1, v1 = 1;
  double value(double px) const { return v0 + (px - px0) / (px1 - px0) * (v1 - v0); }
};
PanelAxis panel_axis(const tinyxml2::XMLElement* panel, const std::string& axis) {
  const auto labels = find_all(find_one(find_one(panel, "g", "axis " + axis), "g", "tick-labels"), "text");
  const char* at = axis == "x" ? "x" : "y";
  return {number_attr(labels.front(), at), std::strtod(labels.front()->GetText(), nullptr), number_attr(labels.back(), at),
          std::strtod(labels.back()->GetText(), nullptr)};
}

// The panel of the page titled `title`.
const tinyxml2::XMLElement* panel_titled(const tinyxml2::XMLElement* root, const std::string& title) {
  for (const tinyxml2::XMLElement* panel : find_all(root, "g", "panel"))
    for (const tinyxml2::XMLElement* t : find_all(panel, "text", "panel-title"))
      if (t->GetText() && title == t->GetText()) return panel;
  ADD_FAILURE() << "no panel titled " << title;
  return nullptr;
}

// The values of a panel's reference lines (by their y pixel).
std::vector<double> reference_values(const tinyxml2::XMLElement* panel) {
  std::vector<double> values;
  const PanelAxis y = panel_axis(panel, "y");
  for (const tinyxml2::XMLElement* l : find_all(panel, "g", "reference-lines"))
    for (const tinyxml2::XMLElement* line : find_all(l, "line")) values.push_back(y.value(number_attr(line, "y1")));
  return values;
}

// The embedded data of the 3-D view.
nlohmann::json scene_3d_data(const std::string& html) {
  const std::string open = "var AMFLAT_3D = ";
  const auto from = html.find(open);
  if (from == std::string::npos) return nullptr;
  const auto to = html.find(";\n", from);
  return nlohmann::json::parse(html.substr(from + open.size(), to - from - open.size()));
}

TEST(PlanHtml, ThePageHoldsTheVerdictTheMarginsAndThePlots) {
  const std::string dir = temp("plan_html");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir).exit_code, 0);
  const std::string html = read_text(dir + "/report.html");
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/"));  // namespaces only: nothing to fetch
  EXPECT_EQ(html.find("https://"), std::string::npos);
  // One inline script (the 3-D view), fetching nothing.
  EXPECT_EQ(html.find("<script"), html.rfind("<script"));
  EXPECT_NE(html.find("<script>"), std::string::npos);
  for (const char* fetch : {"src=", "href=", "fetch(", "XMLHttpRequest", "import(", "WebSocket", "url(http"})
    EXPECT_EQ(html.find(fetch), std::string::npos) << fetch;
  EXPECT_EQ(html.find("nan"), std::string::npos);
  EXPECT_EQ(html.find("NaN"), std::string::npos);
  const auto doc = parse(html);
  const tinyxml2::XMLElement* root = doc->RootElement();
  EXPECT_STREQ(root->Name(), "html");
  EXPECT_EQ(find_all(root, "svg").size(), 5u);  // scene views, limits, joints, clearance and tracking, robustness
  EXPECT_EQ(find_all(root, "canvas").size(), 1u);  // the 3-D view
  EXPECT_EQ(find_all(root, "p", "verdict ok").size(), 1u);
  // One table row per constraint of report.json, plus the header.
  const nlohmann::json report = nlohmann::json::parse(read_text(dir + "/report.json"));
  const auto tables = find_all(root, "table");
  ASSERT_EQ(tables.size(), 4u);  // summary, stages, constraints, the trials' worst limit usage
  EXPECT_EQ(find_all(tables[1], "tr").size(), 8u);  // waypoints, hover, optimization, collision, audit, tracking, robustness
  EXPECT_TRUE(find_all(tables[1], "tr", "bad").empty());
  EXPECT_EQ(find_all(tables[2], "tr").size(), report["constraints"].size() + 1);
  const std::string text = all_text(root);
  for (const char* title : {"thrust", "tilt", "base torque tau_y", "joint 2 torque", "joint 1 angle", "joint 2 rate",
                            "body rates roll, pitch", "body rate yaw", "clearance to the obstacles", "CoM tracking error"})
    EXPECT_NE(text.find(title), std::string::npos) << title;
  // The joint rates against the scene's dq limit (4 rad/s), the clearance against the plan's.
  const std::vector<double> rate_lines = reference_values(panel_titled(root, "joint 1 rate"));
  ASSERT_EQ(rate_lines.size(), 2u);
  EXPECT_NEAR(rate_lines[0], 4.0, 0.01);
  EXPECT_NEAR(rate_lines[1], -4.0, 0.01);
  EXPECT_TRUE(reference_values(panel_titled(root, "body rate yaw")).empty());  // the scene sets no body-rate limit
  const std::vector<double> required = reference_values(panel_titled(root, "clearance to the obstacles"));
  ASSERT_EQ(required.size(), 1u);
  EXPECT_NEAR(required[0], report["clearance"]["required_m"].get<double>(), 1e-3);
  // Each time figure marks the grasp at the first sample carrying the parcel.
  const Scene paper = load_scene_file(scene("paper_delivery.yaml"));
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir + "/trajectory.csv", 2);
  double grasp = -1.0;
  for (std::size_t i = 1; i < samples.size() && grasp < 0; ++i)
    if (samples[i].payload != samples[i - 1].payload) grasp = samples[i].t;
  ASSERT_GT(grasp, 0.5);
  for (const char* title : {"thrust", "joint 1 angle", "clearance to the obstacles", "CoM error envelope (per axis)"}) {
    const tinyxml2::XMLElement* panel = panel_titled(root, title);
    const auto markers = find_all(find_one(panel, "g", "x-markers"), "line");
    ASSERT_EQ(markers.size(), 1u) << title;
    EXPECT_NEAR(panel_axis(panel, "x").value(number_attr(markers[0], "x1")), grasp, 2e-3) << title;
    EXPECT_STREQ(find_one(find_one(panel, "g", "x-marker-labels"), "text")->GetText(), "grasp 0.5 kg");
  }
  // The scene views: the robot at 9 instants labelled with their times, and the tool path.
  const auto views = find_all(root, "svg")[0];
  const auto labels = find_all(find_all(views, "g", "robot-labels").at(0), "text");  // the top view's
  ASSERT_EQ(labels.size(), 9u + 3u);  // the instants, then the task points
  EXPECT_STREQ(labels[0]->GetText(), "t = 0.00 s");
  char last[32];
  std::snprintf(last, sizeof last, "t = %.2f s", samples.back().t);
  EXPECT_STREQ(labels[8]->GetText(), last);
  EXPECT_EQ(find_all(views, "polyline", "tool-path").size(), 2u);
  // The 3-D view's frames: the trajectory's samples, the model's links and tool there.
  const nlohmann::json data = scene_3d_data(html);
  ASSERT_TRUE(data.is_object());
  const nlohmann::json& f = data["frames"];
  ASSERT_GT(f["t"].size(), 100u);
  EXPECT_LE(f["t"].size(), 1000u);
  const Model model = make_model(paper);
  std::size_t checked = 0;
  for (std::size_t frame = 0; frame < f["t"].size(); frame += 37) {
    const double t = f["t"][frame];
    const auto at = std::min_element(samples.begin(), samples.end(), [&](const TrajectorySample& a, const TrajectorySample& b) {
      return std::abs(a.t - t) < std::abs(b.t - t);
    });
    ASSERT_NEAR(at->t, t, 1e-6);
    const RigidBodyState x = rigid_body_state(*at);
    const RobotConfiguration c{x.p_WB, x.R_WB, x.q};
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(f["base_p"][frame][a].get<double>(), x.p_WB[a], 1e-5);
    const std::vector<LinkCapsule> capsules = link_capsules(model, c);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(f["links"][frame][1][3 + a].get<double>(), capsules[1].b_W[a], 1e-5);
    const Eigen::Vector3d tool = tool_point(model, c);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(f["tool"][frame][a].get<double>(), tool[a], 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 3u);
  // Regenerated from the files: the same bytes.
  std::filesystem::remove(dir + "/report.html");
  const CommandResult r = run_amflat("report " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(dir + "/report.html"), html);
  // The required clearance is the report's, not the scene's (0.05 m): verified at 0.2 m, 0.2 m.
  const std::string verified = temp("plan_html_verified");
  std::filesystem::remove_all(verified);
  std::filesystem::create_directories(verified);
  ASSERT_EQ(run_amflat("verify " + scene("paper_delivery.yaml") + " " + dir + "/trajectory.csv --out " + verified +
                       "/report.json --clearance 0.2").exit_code, 0);
  ASSERT_EQ(run_amflat("report " + verified).exit_code, 0);
  const auto verified_doc = parse(read_text(verified + "/report.html"));
  const std::vector<double> held = reference_values(panel_titled(verified_doc->RootElement(), "clearance to the obstacles"));
  ASSERT_EQ(held.size(), 1u);
  EXPECT_NEAR(held[0], 0.2, 1e-3);
}

// Body rates against the scene's body_rate_max (hex_delivery: 3 rad/s roll-pitch, 1.5 rad/s yaw).
TEST(PlanHtml, BodyRatesAreDrawnAgainstTheScenesLimits) {
  const std::string dir = temp("plan_html_hex");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + scene("hex_delivery.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  const auto doc = parse(read_text(dir + "/report.html"));
  const tinyxml2::XMLElement* root = doc->RootElement();
  const std::vector<double> roll_pitch = reference_values(panel_titled(root, "body rates roll, pitch"));
  ASSERT_EQ(roll_pitch.size(), 2u);
  EXPECT_NEAR(roll_pitch[0], 3.0, 0.01);
  EXPECT_NEAR(roll_pitch[1], -3.0, 0.01);
  const std::vector<double> yaw = reference_values(panel_titled(root, "body rate yaw"));
  ASSERT_EQ(yaw.size(), 2u);
  EXPECT_NEAR(yaw[0], 1.5, 0.01);
  EXPECT_NEAR(yaw[1], -1.5, 0.01);
}

// Without an arm there is no tool: no tool path, no joint figure, no tool in the 3-D data.
TEST(PlanHtml, ARobotWithoutArmHasNoToolPath) {
  const std::string dir = temp("plan_html_k0");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + scene("quad_k0.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  const std::string html = read_text(dir + "/report.html");
  const auto doc = parse(html);
  EXPECT_TRUE(find_all(doc->RootElement(), "polyline", "tool-path").empty());
  EXPECT_EQ(find_all(doc->RootElement(), "polyline", "base-path").size(), 2u);
  EXPECT_EQ(all_text(doc->RootElement()).find("joint angles and rates"), std::string::npos);
  const nlohmann::json data = scene_3d_data(html);
  ASSERT_TRUE(data.is_object());
  EXPECT_TRUE(data["frames"]["tool"].empty());
}

// A fallback's page says how long the failed motion-clearance attempt took (its stages' times
// are the fallback's own); a plan without one has no such row.
TEST(PlanHtml, AFallbacksPageShowsTheFailedAttemptsTime) {
  const std::string dir = temp("plan_html_fallback");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + scene("quad_k0.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  const std::string row = "of which the failed motion-clearance attempt (s)";
  EXPECT_EQ(read_text(dir + "/report.html").find(row), std::string::npos);
  nlohmann::json report = nlohmann::json::parse(read_text(dir + "/report.json"));
  EXPECT_EQ(report["times_s"]["first_attempt"], 0.0);
  report["fallback"] = "motion clearance: optimization: y_max: ...; planned with the tilt allowance instead";
  report["times_s"]["first_attempt"] = 1.25;
  write_text(dir + "/report.json", report.dump(2));
  ASSERT_EQ(run_amflat("report " + dir).exit_code, 0);
  const auto doc = parse(read_text(dir + "/report.html"));
  bool found = false;
  for (const auto* tr : find_all(doc->RootElement(), "tr"))
    if (all_text(tr).find(row) != std::string::npos) {
      found = true;
      EXPECT_NE(all_text(tr).find("1.25"), std::string::npos) << all_text(tr);
    }
  EXPECT_TRUE(found);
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
  EXPECT_TRUE(find_all(root, "canvas").empty());  // no trajectory: no 3-D animation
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
