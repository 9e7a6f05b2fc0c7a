// The collision queries against an occupancy map, each checked against brute force over
// every occupied voxel box on 10^4 random configurations of a k = 2 robot (cylinder base,
// capsule links), many of them overlapping or within a few centimetres of the map.
//
// Brute force: a part's separation from each voxel box by FCL's shape-shape GJK (not the map's
// own search, occupancy_box_tree, the code under test), a point's from each box in closed form.
// They agree to 1e-6 m (GJK's tolerances; 1.5e-7 m the largest difference seen).
#include "amflat/collision/collision_checker.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "occupancy_distance_field.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

constexpr double kRes = 0.1;

Scene map_scene() {
  Scene scene = parse_scene(R"(
name: test
robot:
  base: {mass: 2.7, inertia: [0.03, 0.03, 0.05], collision: {type: cylinder, radius: 0.3, length: 0.1}}
  limits: {thrust: [2, 80], tilt_max: 0.6, base_torque: [4, 4, 2]}
  arm:
    mount: {xyz: [0, 0, -0.1], rpy: [1.5707963267948966, 0, 0]}
    links:
      - {dh: {a: 0.25}, mass: 0.25, com: [-0.125, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
      - {dh: {a: 0.2}, mass: 0.25, com: [-0.1, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 5]}
task:
  start: {xyz: [0, 0, 1], q: [0, 0]}
  goal: {xyz: [1, 0, 1], q: [0, 0]}
)",
                            "<test>");
  // A wall with holes at x = 0.8, a floor patch and scattered points (a cloud's clutter).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1500; ++i) {
    const double y = u(rng), z = 1.0 + u(rng);
    if (std::hypot(y - 0.2, z - 1.1) > 0.3) points.emplace_back(0.8 + 0.01 * u(rng), y, z);
    points.emplace_back(u(rng), u(rng), 0.02 * u(rng));
  }
  for (int i = 0; i < 150; ++i) points.emplace_back(u(rng), u(rng), 1.0 + u(rng));
  scene.world.maps.push_back(std::make_shared<OccupancyMap>(voxelize_points(points, kRes)));
  return scene;
}

double point_box_distance(const Eigen::Vector3d& p, const OccupiedVoxel& v) {
  return ((p - v.centre_W).cwiseAbs() - Eigen::Vector3d::Constant(0.5 * v.size)).cwiseMax(0.0).norm();
}

double point_map_distance(const Eigen::Vector3d& p, const OccupancyMap& map) {
  double best = std::numeric_limits<double>::infinity();
  for (const OccupiedVoxel& v : map.voxels) best = std::min(best, point_box_distance(p, v));
  return best;
}

// The robot's parts as FCL primitives at x, and the brute-force separation from the map: -1
// when a part overlaps a voxel.
struct BruteForce {
  const OccupancyMap& map;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> voxels;

  explicit BruteForce(const OccupancyMap& m) : map(m) {
    for (const OccupiedVoxel& v : map.voxels) {
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = v.centre_W;
      voxels.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(v.size, v.size, v.size), X));
      voxels.back()->computeAABB();
    }
  }

  static std::vector<std::unique_ptr<fcl::CollisionObjectd>> parts(const Model& model, const RobotConfiguration& x) {
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> out;
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = x.R_WB;
    X.translation() = x.p_WB;
    out.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Cylinderd>(0.3, 0.1), X));
    for (const LinkCapsule& c : link_capsules(model, x)) {
      const Eigen::Vector3d axis = c.b_W - c.a_W;
      fcl::Transform3d L = fcl::Transform3d::Identity();
      L.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized()).toRotationMatrix();
      L.translation() = 0.5 * (c.a_W + c.b_W);
      out.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(c.radius, axis.norm()), L));
    }
    for (auto& p : out) p->computeAABB();
    return out;
  }

  double separation(const Model& model, const RobotConfiguration& x) const {
    double best = std::numeric_limits<double>::infinity();
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    request.distance_tolerance = 1e-10;
    for (auto& part : parts(model, x)) {
      for (const auto& voxel : voxels) {
        if (part->getAABB().distance(voxel->getAABB()) >= best) continue;  // a lower bound: no closer
        fcl::CollisionRequestd crequest;
        fcl::CollisionResultd cresult;
        if (fcl::collide(part.get(), voxel.get(), crequest, cresult) > 0) return -1.0;
        fcl::DistanceResultd result;
        fcl::distance(part.get(), voxel.get(), request, result);
        best = std::min(best, result.min_distance);
      }
    }
    return best;
  }
};

RobotConfiguration random_configuration(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotConfiguration x;
  x.p_WB = Eigen::Vector3d(1.1 * u(rng), 1.1 * u(rng), 1.0 + 0.9 * u(rng));
  x.R_WB = rotation_from_rpy(Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), M_PI * u(rng)));
  x.q = Eigen::Vector2d(3.0 * u(rng), 3.0 * u(rng));
  return x;
}

TEST(OccupancyCollision, EveryQueryAgreesWithBruteForce) {
  const Scene scene = map_scene();
  const OccupancyMap& map = *scene.world.maps[0];
  ASSERT_GT(map.voxels.size(), 300u);
  CollisionOptions options;
  options.self_collision = false;
  CollisionChecker checker(scene, options);
  ASSERT_EQ(checker.obstacle_count(), 1);
  const BruteForce brute(map);
  const Model& model = checker.model();
  std::mt19937 rng(5);
  int overlapping = 0, near = 0, sphere_pairs = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const RobotConfiguration x = random_configuration(rng);
    const double expected = brute.separation(model, x);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", brute force " + std::to_string(expected));
    overlapping += expected < 0.0;
    near += expected >= 0.0 && expected < 0.1;
    ASSERT_EQ(checker.in_collision(x), expected < 0.0);
    ASSERT_EQ(checker.first_contact(x).found, expected < 0.0);
    const double separation = checker.obstacle_separation(x);
    if (expected < 0.0) {
      ASSERT_EQ(separation, -1.0);
    } else {
      ASSERT_NEAR(separation, expected, 1e-6);
      const ClosestPair pair = checker.closest_obstacle(x);
      ASSERT_TRUE(pair.found);
      ASSERT_EQ(pair.obstacle, 0);
      ASSERT_NEAR(pair.distance, expected, 1e-6);
      // The nearest points: the map's on a voxel, the gap between them the distance (fcl#639, #504).
      ASSERT_LT(point_map_distance(pair.point_other_W, map), 1e-6);
      ASSERT_NEAR((pair.point_robot_W - pair.point_other_W).norm(), pair.distance, 1e-6);
      for (const double clearance : {0.02, 0.05, 0.1})
        if (std::abs(expected - clearance) > 1e-6) {
          ASSERT_EQ(checker.clear_by(x, clearance), expected >= clearance);
        }
    }
    // The optimizer's pairs: each covering sphere of each link, and the base's core.
    std::vector<PartObstaclePair> pairs{{0, 0, true}};
    for (int link = 1; link <= 2; ++link)
      for (int j = 0; j < checker.sphere_count(link); ++j) pairs.push_back({link, 0, false, -1, j});
    const std::vector<LinkCapsule> capsules = link_capsules(model, x);
    for (const PartObstaclePair& p : pairs) {
      std::vector<ClosestPair> out;
      Eigen::Vector3d centre = x.p_WB;
      double reach = std::hypot(0.3, 0.05);  // the base's circumradius
      if (p.sphere >= 0) {
        const LinkCapsule& c = capsules[static_cast<std::size_t>(p.part - 1)];
        const LinkSpheres s = link_spheres((c.b_W - c.a_W).norm(), c.radius);
        centre = c.a_W + (c.b_W - c.a_W) * p.sphere / (s.count - 1);
        reach = s.radius;
      }
      const double centre_distance = point_map_distance(centre, map);
      if (!checker.pair_separations(x, {p}, out)) {
        ASSERT_LT(centre_distance, 1e-6);  // only an overlapping centre has no value
        continue;
      }
      ++sphere_pairs;
      // GJK on a centre ball 1e-6 m thick: agreement to 1e-6 m (1.5e-7 seen).
      ASSERT_NEAR(out[0].distance, centre_distance - reach, 1e-6);
      ASSERT_LT(point_map_distance(out[0].point_other_W, map), 1e-6);
    }
  }
  // The sample exercises every case.
  EXPECT_GT(overlapping, 1000);
  EXPECT_GT(near, 500);
  EXPECT_GT(sphere_pairs, 50000);
}

// The distance field's bound: never above the exact distance, at most 2 sqrt(3) res below it.
TEST(OccupancyCollision, DistanceFieldBoundsTheDistanceFromBelow) {
  const Scene scene = map_scene();
  const auto field = detail::distance_field(scene.world.maps[0]);
  ASSERT_EQ(field, detail::distance_field(scene.world.maps[0]));  // built once per map
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Eigen::Vector3d p(1.6 * u(rng), 1.6 * u(rng), 1.0 + 1.5 * u(rng));
    const double exact = point_map_distance(p, *scene.world.maps[0]), bound = field->lower_bound(p);
    ASSERT_LE(bound, exact + 1e-9) << p.transpose();
    worst = std::max(worst, exact - bound);
  }
  EXPECT_LE(worst, 2.0 * std::sqrt(3.0) * kRes + 1e-9);
  EXPECT_GT(worst, 0.01);  // the sample reaches the bound's slack
}

}  // namespace
}  // namespace amflat
