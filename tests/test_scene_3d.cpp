// report.html's 3-D view: the data it embeds is the model's geometry (link_capsules,
// tool_point, the base pose, the obstacles' edges) at the chosen frames, with bounded frames,
// bounded mesh triangles, 7 significant digits and nothing that could end the script.
#include "amflat/report/scene_3d.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene_loader.hpp"

#include "xml_test_helpers.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace amflat {
namespace {

using json = nlohmann::json;

Scene load(const std::string& name) { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name); }

// A motion sampled every dt: the base on a helix, rolling and yawing, the joints swinging.
std::vector<TrajectorySample> motion(int k, double dt, int n) {
  std::vector<TrajectorySample> samples;
  for (int i = 0; i < n; ++i) {
    TrajectorySample s;
    s.t = i * dt;
    s.p_WB = Eigen::Vector3d(std::cos(0.3 * s.t), std::sin(0.3 * s.t), 1.0 + 0.05 * s.t);
    s.rpy = Eigen::Vector3d(0.1 * std::sin(s.t), -0.05, 0.2 * s.t);
    s.q = Eigen::VectorXd::Constant(k, 0.0);
    for (int j = 0; j < k; ++j) s.q[j] = -1.0 + 0.3 * std::sin(s.t + j);
    s.dq = Eigen::VectorXd::Zero(k);
    s.ddq = s.dq;
    s.tau_joints = s.dq;
    samples.push_back(s);
  }
  return samples;
}

Eigen::Vector3d vec(const json& a, std::size_t at = 0) { return {a[at].get<double>(), a[at + 1].get<double>(), a[at + 2].get<double>()}; }

// 7 significant digits: within 1e-6 relative (and a little absolute for values near 0).
void expect_near(const Eigen::Vector3d& got, const Eigen::Vector3d& want) {
  EXPECT_LT((got - want).norm(), 1e-6 * (1.0 + want.norm())) << got.transpose() << " vs " << want.transpose();
}

TEST(Scene3d, FramesAreTheModelsGeometryEvery20Milliseconds) {
  const Scene scene = load("paper_delivery.yaml");
  const Model model = make_model(scene);
  const std::vector<TrajectorySample> samples = motion(2, 0.005, 1203);  // 6.01 s
  const json data = json::parse(scene_3d_json(scene, samples));
  const json& f = data["frames"];
  // Every 4th sample (0.02 s), and the last one (6.01 s is not a multiple).
  ASSERT_EQ(f["t"].size(), 302u);
  EXPECT_NEAR(f["t"][1].get<double>(), 0.02, 1e-9);
  EXPECT_NEAR(f["t"].back().get<double>(), 6.01, 1e-9);
  for (const std::size_t frame : {std::size_t{0}, std::size_t{7}, std::size_t{150}, std::size_t{301}}) {
    const std::size_t i = frame == 301 ? samples.size() - 1 : 4 * frame;
    const RigidBodyState s = rigid_body_state(samples[i]);
    const RobotConfiguration x{s.p_WB, s.R_WB, s.q};
    EXPECT_NEAR(f["t"][frame].get<double>(), samples[i].t, 1e-6);
    expect_near(vec(f["base_p"][frame]), x.p_WB);
    for (int r = 0; r < 3; ++r) expect_near(vec(f["base_R"][frame], 3 * r), x.R_WB.row(r).transpose());
    const std::vector<LinkCapsule> capsules = link_capsules(model, x);
    ASSERT_EQ(f["links"][frame].size(), 2u);
    for (std::size_t l = 0; l < 2; ++l) {
      expect_near(vec(f["links"][frame][l], 0), capsules[l].a_W);
      expect_near(vec(f["links"][frame][l], 3), capsules[l].b_W);
    }
    expect_near(vec(f["tool"][frame]), tool_point(model, x));
  }
  EXPECT_EQ(data["link_radius"], json::array({0.02, 0.02}));
  // The task points, their base and tool.
  ASSERT_EQ(data["task_points"].size(), 3u);
  EXPECT_EQ(data["task_points"][1]["label"], "via 0");
  expect_near(vec(data["task_points"][1]["p"]), Eigen::Vector3d(1, 1, 1.5));
  expect_near(vec(data["task_points"][1]["tool"]),
              tool_point(model, hover_configuration({1, 1, 1.5}, 0.5, Eigen::Vector2d(-0.3, 0.2))));
}

TEST(Scene3d, ObstaclesAreTheirEdgesInTheWorld) {
  const Scene scene = load("paper_delivery.yaml");
  const json data = json::parse(scene_3d_json(scene, motion(2, 0.005, 10)));
  const json& obstacles = data["obstacles"];
  ASSERT_EQ(obstacles.size(), 4u);
  EXPECT_EQ(obstacles[0]["type"], "box");  // size [1, 1, 2] at (2, 0, 1): corners x 1.5..2.5, y -0.5..0.5, z 0..2
  ASSERT_EQ(obstacles[0]["lines"].size(), 6u);  // two loops and four sides: 12 edges
  for (const json& line : obstacles[0]["lines"])
    for (std::size_t k = 0; k < line.size(); k += 3) {
      const Eigen::Vector3d p = vec(line, k);
      EXPECT_NEAR(std::abs(p.x() - 2.0), 0.5, 1e-9);
      EXPECT_NEAR(std::abs(p.y()), 0.5, 1e-9);
      EXPECT_NEAR(std::abs(p.z() - 1.0), 1.0, 1e-9);
    }
  EXPECT_EQ(obstacles[1]["type"], "sphere");  // radius 0.5 at (0, 2, 1.5): every point on it
  for (const json& line : obstacles[1]["lines"])
    for (std::size_t k = 0; k < line.size(); k += 3) EXPECT_NEAR((vec(line, k) - Eigen::Vector3d(0, 2, 1.5)).norm(), 0.5, 1e-6);
  EXPECT_EQ(obstacles[2]["type"], "cylinder");  // radius 0.2, length 3 at (-2, 0, 1.5)
  for (const json& line : obstacles[2]["lines"])
    for (std::size_t k = 0; k < line.size(); k += 3) {
      const Eigen::Vector3d p = vec(line, k);
      EXPECT_NEAR(std::hypot(p.x() + 2.0, p.y()), 0.2, 1e-6);
      EXPECT_LE(std::abs(p.z() - 1.5), 1.5 + 1e-9);
    }
  EXPECT_EQ(obstacles[3]["type"], "capsule");  // radius 0.1, length 1 at (0, -2, 1): within r of its axis
  for (const json& line : obstacles[3]["lines"])
    for (std::size_t k = 0; k < line.size(); k += 3) {
      const Eigen::Vector3d p = vec(line, k);
      const double along = std::clamp(p.z() - 1.0, -0.5, 0.5);
      EXPECT_NEAR((p - Eigen::Vector3d(0, -2, 1.0 + along)).norm(), 0.1, 1e-6);
    }
  // The base's outline in B: the cylinder of radius 0.3, length 0.1.
  for (const json& line : data["base_lines"])
    for (std::size_t k = 0; k < line.size(); k += 3) EXPECT_NEAR(std::hypot(line[k].get<double>(), line[k + 1].get<double>()), 0.3, 1e-6);
  expect_near(vec(data["bounds"]["min"]), Eigen::Vector3d(-5, -5, 0));
  expect_near(vec(data["bounds"]["max"]), Eigen::Vector3d(5, 5, 4));
}

TEST(Scene3d, FramesAndMeshTrianglesAreCapped) {
  const Scene scene = load("open_field.yaml");  // a boulder mesh
  const std::vector<TrajectorySample> samples = motion(2, 0.001, 30001);  // 30 s every 1 ms
  const json full = json::parse(scene_3d_json(scene, samples));
  EXPECT_LE(full["frames"]["t"].size(), 1000u);
  EXPECT_GE(full["frames"]["t"].size(), 900u);
  EXPECT_NEAR(full["frames"]["t"].back().get<double>(), 30.0, 1e-9);
  const long total = full["mesh_triangles"]["total"];
  ASSERT_GE(total, 8);
  EXPECT_EQ(full["mesh_triangles"]["drawn"], total);
  Scene3dOptions options;
  options.max_mesh_triangles = 4;
  const json capped = json::parse(scene_3d_json(scene, samples, options));
  EXPECT_LE(capped["mesh_triangles"]["drawn"].get<long>(), 4);
  EXPECT_GE(capped["mesh_triangles"]["drawn"].get<long>(), 2);
  EXPECT_EQ(capped["obstacles"][3]["lines"].size(), capped["mesh_triangles"]["drawn"].get<std::size_t>());
  const std::string html = scene_3d_html(scene, samples, options);
  EXPECT_NE(html.find("triangles are drawn"), std::string::npos);
  EXPECT_EQ(scene_3d_html(scene, samples).find("triangles are drawn"), std::string::npos);
}

TEST(Scene3d, ARobotWithoutArmHasNoLinksAndNoTool) {
  const Scene scene = load("quad_k0.yaml");
  const json data = json::parse(scene_3d_json(scene, motion(0, 0.005, 100)));
  EXPECT_TRUE(data["frames"]["tool"].empty());
  for (const json& links : data["frames"]["links"]) EXPECT_TRUE(links.empty());
  EXPECT_EQ(data["base_lines"].size(), 6u);  // a box
}

TEST(Scene3d, NumbersAreShortFiniteAndTheTextCannotEndTheScript) {
  Scene scene = load("paper_delivery.yaml");
  scene.name = "a <b> & ]]> </script>";
  std::vector<TrajectorySample> samples = motion(2, 0.005, 50);
  samples[4].p_WB.x() = 0.1234567890123;  // a frame (every 4th sample)
  const std::string text = scene_3d_json(scene, samples);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find('<'), std::string::npos);
  EXPECT_EQ(json::parse(text)["name"], scene.name);
  EXPECT_NE(text.find("0.1234568"), std::string::npos);
  EXPECT_EQ(text.find("0.12345679"), std::string::npos);
  const std::string html = scene_3d_html(scene, samples);
  const auto open = html.find("<![CDATA["), close = html.find("]]>");
  ASSERT_NE(open, std::string::npos);
  EXPECT_EQ(close, html.rfind("]]>"));  // one CDATA section, ended once
  EXPECT_EQ(html.find("</", open), html.find("</script>", open));
  EXPECT_NO_THROW(amflat::testing::parse("<div>" + html + "</div>"));
  samples[8].q[1] = std::nan("");  // a frame
  EXPECT_THROW(scene_3d_json(scene, samples), std::invalid_argument);
  EXPECT_THROW(scene_3d_json(scene, {}), std::invalid_argument);
}

}  // namespace
}  // namespace amflat
