// A plan through a shipped map scene, checked independently of FCL and of the voxels: every
// sample of trajectory.csv keeps the robot (cylinder base, capsule links, in closed form) at
// least world.clearance from every raw point of the scan; and the report draws the map.
#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace amflat {
namespace {

using testing::run_amflat;
using testing::scene;
using testing::temp;

// A point's distance from a solid cylinder (radius r, length l along z, centred), in its frame.
double cylinder_distance(const Eigen::Vector3d& p, double r, double l) {
  const double radial = std::max(std::hypot(p.x(), p.y()) - r, 0.0), axial = std::max(std::abs(p.z()) - 0.5 * l, 0.0);
  return std::hypot(radial, axial);
}

double capsule_distance(const Eigen::Vector3d& p, const LinkCapsule& c) {
  const Eigen::Vector3d axis = c.b_W - c.a_W;
  const double s = axis.squaredNorm() > 0.0 ? std::clamp((p - c.a_W).dot(axis) / axis.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (c.a_W + s * axis)).norm() - c.radius;
}

TEST(OccupancyPlan, CloudScenePlanKeepsItsClearanceFromTheRawPoints) {
  const std::string dir = temp("occupancy_plan_cloud");
  std::filesystem::remove_all(dir);
  const testing::CommandResult r = run_amflat("plan " + scene("cluttered_room_cloud.yaml") + " --out " + dir + " --no-track");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The report's scene views draw the voxels (top and side), and so does its 3-D view.
  const std::string html = testing::read_text(dir + "/report.html");
  std::size_t groups = 0;
  for (std::size_t at = html.find("class=\"map-voxels\""); at != std::string::npos; at = html.find("class=\"map-voxels\"", at + 1))
    ++groups;
  EXPECT_EQ(groups, 2u);
  EXPECT_NE(html.find("\"type\":\"voxels\""), std::string::npos);

  const Scene s = load_scene_file(scene("cluttered_room_cloud.yaml"));
  ASSERT_EQ(s.world.maps.size(), 1u);
  const std::vector<Eigen::Vector3d>& points = s.world.maps[0]->points_W;
  ASSERT_GT(points.size(), 10000u);
  const Shape& base = s.robot.base.collision;
  ASSERT_EQ(base.type, Shape::Type::Cylinder);
  const Model model = make_model(s);
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir + "/trajectory.csv", s.robot.dof());
  ASSERT_GE(samples.size(), 100u);
  double least = std::numeric_limits<double>::infinity();
  for (const TrajectorySample& sample : samples) {
    const RobotConfiguration x{sample.p_WB, rotation_from_rpy(sample.rpy), sample.q};
    const std::vector<LinkCapsule> links = link_capsules(model, x);
    for (const Eigen::Vector3d& p : points) {
      // Far points cannot be the nearest: the robot reaches less than 1 m from its base.
      if ((p - x.p_WB).squaredNorm() > 1.0) continue;
      least = std::min(least, cylinder_distance(x.R_WB.transpose() * (p - x.p_WB), base.radius, base.length));
      for (const LinkCapsule& c : links) least = std::min(least, capsule_distance(p, c));
    }
  }
  EXPECT_GE(least, s.world.clearance - 1e-9);
  EXPECT_LT(least, 1.0);  // the room is close enough to matter
}

}  // namespace
}  // namespace amflat
