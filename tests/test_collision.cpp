// Whole-body collision queries against hand-computed geometry.
#include "amflat/collision/collision_checker.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <random>

namespace amflat {
namespace {

// A k = 2 planar arm (links of 0.25 m and 0.2 m along x in the base x-z plane, as the paper's
// scene, mounted mount_z below the base origin) under a 0.3 m x 0.1 m cylinder base, with the
// given obstacles.
Scene arm_scene(const std::string& obstacles, double mount_z = -0.1) {
  return parse_scene(R"(
name: test
robot:
  base: {mass: 2.7, inertia: [0.03, 0.03, 0.05], collision: {type: cylinder, radius: 0.3, length: 0.1}}
  limits: {thrust: [2, 80], tilt_max: 0.6, base_torque: [4, 4, 2]}
  arm:
    mount: {xyz: [0, 0, )" + std::to_string(mount_z) + R"(], rpy: [1.5707963267948966, 0, 0]}
    links:
      - {dh: {a: 0.25}, mass: 0.25, com: [-0.125, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
      - {dh: {a: 0.2}, mass: 0.25, com: [-0.1, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 5]}
  obstacles: )" + obstacles + R"(
task:
  start: {xyz: [0, 0, 1], q: [0, 0]}
  goal: {xyz: [1, 0, 1], q: [0, 0]}
)",
                     "<test>");
}

TEST(Collision, ArmCapsulesFollowTheDhChain) {
  const Scene scene = arm_scene("[]");
  CollisionChecker checker(scene);
  // q = 0: both links along +x_B, 0.1 below the base origin.
  const RobotConfiguration x = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(0.0, 0.0));
  const std::vector<LinkCapsule> c = link_capsules(checker.model(), x);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(c[0].a_W.isApprox(Eigen::Vector3d(0, 0, 0.9), 1e-12));
  EXPECT_TRUE(c[0].b_W.isApprox(Eigen::Vector3d(0.25, 0, 0.9), 1e-12));
  EXPECT_TRUE(c[1].b_W.isApprox(Eigen::Vector3d(0.45, 0, 0.9), 1e-12));
  // The joint axes lie along y (the mount is rolled by pi/2): q1 = pi/2 turns link 1 vertical.
  const RobotConfiguration up = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(M_PI / 2, 0.0));
  const std::vector<LinkCapsule> u = link_capsules(checker.model(), up);
  EXPECT_NEAR(u[0].b_W.x(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(u[0].b_W.z() - 0.9), 0.25, 1e-12);
}

TEST(Collision, SphereObstacleDistancesAreExact) {
  // A sphere of radius 0.1 at (0.35, 0, 0.65): 0.25 below the link-2 axis at x = 0.35.
  const Scene scene = arm_scene("[{type: sphere, radius: 0.1, xyz: [0.35, 0, 0.65]}]");
  CollisionChecker checker(scene);
  const RobotConfiguration x = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(0.0, 0.0));
  const ClosestPair p = checker.closest_obstacle(x);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.robot_part, 2);
  EXPECT_EQ(p.obstacle, 0);
  EXPECT_NEAR(p.distance, 0.25 - 0.1 - 0.02, 1e-6);
  EXPECT_NEAR(p.point_robot_W.z(), 0.88, 1e-5);  // the bottom of link 2 above the centre
  EXPECT_NEAR(p.point_other_W.z(), 0.75, 1e-5);  // the top of the sphere
  EXPECT_FALSE(checker.in_collision(x));
  EXPECT_TRUE(checker.clear_by(x, 0.12));
  EXPECT_FALSE(checker.clear_by(x, 0.14));
  // 0.15 lower: the link dips 0.02 into the sphere.
  const RobotConfiguration low = hover_configuration({0, 0, 0.85}, 0.0, Eigen::Vector2d(0.0, 0.0));
  EXPECT_TRUE(checker.in_collision(low));
  EXPECT_NEAR(checker.closest_obstacle(low).distance, -0.02, 1e-5);
}

TEST(Collision, BaseCylinderAgainstABox) {
  // A box whose top face is at z = 0.5; the base cylinder's bottom is at z_B - 0.05, but the
  // arm hangs lower (z_B - 0.1 - 0.02 with q = 0): the arm is closer.
  const Scene scene = arm_scene("[{type: box, size: [2, 2, 1], xyz: [0, 0, 0]}]");
  CollisionChecker checker(scene);
  const RobotConfiguration x = hover_configuration({0, 0, 0.8}, 0.3, Eigen::Vector2d(0.0, 0.0));
  const ClosestPair p = checker.closest_obstacle(x);
  EXPECT_NEAR(p.distance, 0.8 - 0.1 - 0.02 - 0.5, 1e-6);
  EXPECT_NE(p.robot_part, 0);
}

// The robot's parts and the obstacles as FCL objects of their own, built from the scene's
// numbers and link_capsules: the checker's measures against FCL's, computed apart from it.
struct FclWorld {
  std::vector<std::shared_ptr<fcl::CollisionObjectd>> parts, obstacles;
};

fcl::Transform3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

FclWorld fcl_world(const Model& model, const RobotConfiguration& x) {
  FclWorld w;
  w.parts.push_back(std::make_shared<fcl::CollisionObjectd>(std::make_shared<fcl::Cylinderd>(0.3, 0.1), pose(x.R_WB, x.p_WB)));
  for (const LinkCapsule& c : link_capsules(model, x)) {
    const Eigen::Vector3d axis = c.b_W - c.a_W;
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
    w.parts.push_back(std::make_shared<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(c.radius, axis.norm()),
                                                               pose(R, 0.5 * (c.a_W + c.b_W))));
  }
  const Eigen::Matrix3d tilted = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  w.obstacles.push_back(std::make_shared<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(0.4, 0.3, 0.5), pose(tilted, {0.6, 0.0, 1.0})));
  w.obstacles.push_back(std::make_shared<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(0.15), pose(Eigen::Matrix3d::Identity(), {-0.5, 0.3, 1.0})));
  w.obstacles.push_back(std::make_shared<fcl::CollisionObjectd>(std::make_shared<fcl::Cylinderd>(0.1, 2.0), pose(Eigen::Matrix3d::Identity(), {0.0, -0.6, 1.0})));
  for (auto& o : w.parts) o->computeAABB();
  for (auto& o : w.obstacles) o->computeAABB();
  return w;
}

// Overlap by FCL's collide, else FCL's distance (libccd, tight tolerance).
double fcl_separation(fcl::CollisionObjectd& a, fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd creq;
  fcl::CollisionResultd cres;
  if (fcl::collide(&a, &b, creq, cres) > 0) return -1.0;
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-12;
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  return result.min_distance;
}

// Over random poses of the whole robot among a tilted box, a sphere and a cylinder, the
// checker's separations (whatever shortcut they take: GJK's certificate for disjoint convex
// pairs, FCL's overlap test otherwise) are FCL's: an overlap exactly where FCL's collide
// finds one, the separation to 1e-6 m elsewhere, and each pair's nearest points on its
// shapes' surfaces at that distance apart.
TEST(Collision, SeparationsAreFclsOnRandomPosesOfTheWholeRobot) {
  const Scene scene = arm_scene(
      "[{type: box, size: [0.4, 0.3, 0.5], xyz: [0.6, 0.0, 1.0], rpy: [0.3, 0, 0.4]},"
      " {type: sphere, radius: 0.15, xyz: [-0.5, 0.3, 1.0]},"
      " {type: cylinder, radius: 0.1, length: 2.0, xyz: [0.0, -0.6, 1.0]}]");
  CollisionChecker checker(scene);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int overlaps = 0, disjoint = 0;
  std::vector<ClosestPair> out;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(0.6 * u(rng), 0.6 * u(rng), 1.0 + 0.5 * u(rng));
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitY())).toRotationMatrix();
    const RobotConfiguration x{p, R, Eigen::Vector2d(3.0 * u(rng), 3.0 * u(rng))};
    FclWorld w = fcl_world(checker.model(), x);
    double least = INFINITY;
    for (int part = 0; part < 3; ++part)
      for (int obstacle = 0; obstacle < 3; ++obstacle) {
        const double expected = fcl_separation(*w.parts[part], *w.obstacles[obstacle]);
        least = std::min(least, expected);
        const bool measured = checker.pair_separations(x, {{part, obstacle}}, out);
        SCOPED_TRACE("pose " + std::to_string(i) + ", part " + std::to_string(part) + ", obstacle " + std::to_string(obstacle));
        if (expected < 0.0) {
          EXPECT_FALSE(measured);
          continue;
        }
        ASSERT_TRUE(measured);
        EXPECT_NEAR(out[0].distance, expected, 1e-6);
        EXPECT_NEAR((out[0].point_robot_W - out[0].point_other_W).norm(), out[0].distance, 1e-6);
        // The robot's point on the part, the other on the obstacle: FCL's distance from each
        // point (a tiny sphere) to its own shape is zero, to the other shape the separation.
        auto ball_at = [](const Eigen::Vector3d& c) {
          return fcl::CollisionObjectd(std::make_shared<fcl::Sphered>(1e-9), pose(Eigen::Matrix3d::Identity(), c));
        };
        fcl::CollisionObjectd robot_point = ball_at(out[0].point_robot_W), other_point = ball_at(out[0].point_other_W);
        EXPECT_LT(std::max(fcl_separation(robot_point, *w.parts[part]), 0.0), 1e-6);
        EXPECT_LT(std::max(fcl_separation(other_point, *w.obstacles[obstacle]), 0.0), 1e-6);
      }
    const double separation = checker.obstacle_separation(x);
    if (least < 0.0) {
      EXPECT_EQ(separation, -1.0) << "pose " << i;
      ++overlaps;
    } else {
      EXPECT_NEAR(separation, least, 1e-6) << "pose " << i;
      EXPECT_NEAR(checker.closest_obstacle(x).distance, least, 1e-6) << "pose " << i;
      ++disjoint;
    }
  }
  // Both kinds, many times over.
  EXPECT_GT(overlaps, 300);
  EXPECT_GT(disjoint, 300);
}

TEST(Collision, SelfCollisionOfTheFoldedArm) {
  // Mounted 6 cm below the base origin, 1 cm below the cylinder's bottom face.
  const Scene scene = arm_scene("[]", -0.06);
  CollisionChecker checker(scene);
  // Link 2 folded back under link 1 (q2 = pi): it runs from x = 0.25 back to 0.05, under the
  // base cylinder (radius 0.3), its axis 1 cm below the bottom face: 1 cm of penetration.
  const RobotConfiguration folded = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(0.0, M_PI));
  const ClosestPair s = checker.closest_self(folded);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.robot_part, 0);
  EXPECT_EQ(s.other_part, 2);
  EXPECT_NEAR(s.distance, 0.01 - 0.02, 1e-5);
  EXPECT_TRUE(checker.in_collision(folded));
  // Straight, link 2 runs from x = 0.25 to 0.45: only its first 5 cm are under the base.
  const RobotConfiguration straight = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(checker.closest_self(straight).distance, 0.01 - 0.02, 1e-5);
  // Hanging down (q1 = -pi/2 or pi/2, whichever points down), the arm is far from the base.
  for (double q1 : {M_PI / 2, -M_PI / 2}) {
    const RobotConfiguration hanging = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(q1, 0.0));
    if (link_capsules(checker.model(), hanging)[1].b_W.z() < 0.8) {
      EXPECT_FALSE(checker.in_collision(hanging));
      EXPECT_NEAR(checker.closest_self(hanging).distance, 0.95 - (0.94 - 0.25) - 0.02, 1e-5);  // base bottom to link 2 top
    }
  }
}

}  // namespace
}  // namespace amflat

namespace amflat {
namespace {

// A mesh obstacle (a unit-cube STL scaled to 0.4 x 0.6 x 0.8, yawed) measures as the same
// box given as a primitive.
TEST(Collision, MeshObstaclesMeasureAsTheirPrimitive) {
  const std::string stl = std::string(AMFLAT_SOURCE_DIR) + "/tests/data/unit_cube.stl";
  const Scene mesh = arm_scene("[{type: mesh, file: " + stl + ", scale: [0.4, 0.6, 0.8], xyz: [0.6, 0.1, 0.3], rpy: [0, 0, 0.5]}]");
  const Scene box = arm_scene("[{type: box, size: [0.4, 0.6, 0.8], xyz: [0.6, 0.1, 0.3], rpy: [0, 0, 0.5]}]");
  ASSERT_EQ(mesh.world.obstacles[0].shape.type, Shape::Type::Mesh);
  CollisionChecker with_mesh(mesh), with_box(box);
  for (double z : {1.2, 1.0, 0.9, 0.85}) {
    for (double q1 : {0.0, -0.6, -1.2}) {
      const RobotConfiguration x = hover_configuration({0.2, 0.0, z}, 0.3, Eigen::Vector2d(q1, 0.4));
      const ClosestPair m = with_mesh.closest_obstacle(x), b = with_box.closest_obstacle(x);
      EXPECT_EQ(with_mesh.in_collision(x), with_box.in_collision(x)) << z << " " << q1;
      if (b.distance > 0.0) {
        EXPECT_NEAR(m.distance, b.distance, 1e-6) << z << " " << q1;
        // The closest points in W (the clearance rows' gradients use them): the obstacle's on
        // the box's surface, the distance apart (where parallel faces make them not unique,
        // and two parts tie, they need not be the primitive's).
        const Eigen::Matrix3d R_WO = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector3d in_box = R_WO.transpose() * (m.point_other_W - Eigen::Vector3d(0.6, 0.1, 0.3));
        const Eigen::Vector3d half(0.2, 0.3, 0.4);
        EXPECT_LT((in_box.cwiseAbs() - half).maxCoeff(), 1e-6) << z << " " << q1;
        EXPECT_GT((in_box.cwiseAbs() - half).maxCoeff(), -1e-6) << z << " " << q1;
        EXPECT_NEAR((m.point_robot_W - m.point_other_W).norm(), m.distance, 1e-6);
        // The links' covering spheres (the clearance rows' parts): FCL measures a ball
        // against a mesh by its own sphere-triangle routine, whose points are local.
        for (int link = 1; link <= 2; ++link)
          for (int sphere = 0; sphere < with_mesh.sphere_count(link); ++sphere) {
            std::vector<ClosestPair> pm, pb;
            const PartObstaclePair pair{link, 0, false, -1, sphere};
            if (!with_mesh.pair_separations(x, {pair}, pm) || !with_box.pair_separations(x, {pair}, pb)) continue;
            EXPECT_NEAR(pm[0].distance, pb[0].distance, 1e-6);
            EXPECT_LT((pm[0].point_robot_W - pb[0].point_robot_W).norm(), 1e-6) << link << " " << sphere;
            EXPECT_LT((pm[0].point_other_W - pb[0].point_other_W).norm(), 1e-6) << link << " " << sphere;
          }
        EXPECT_EQ(with_mesh.clear_by(x, b.distance - 1e-4), true);
        EXPECT_EQ(with_mesh.clear_by(x, b.distance + 1e-4), false);
      } else {
        EXPECT_EQ(m.distance, 0.0);  // meshes report contact, not depth
      }
    }
  }
}

// A copy shares the loaded world: it answers as the original after the mesh file is gone
// (nothing is read again), and it moves its own robot objects (queries on the copy leave
// the original's answers as they were).
TEST(Collision, ACopySharesTheLoadedWorldAndMovesItsOwnRobot) {
  const std::string stl = std::string(AMFLAT_BINARY_DIR) + "/test_collision_copy_cube.stl";
  {
    std::ifstream in(std::string(AMFLAT_SOURCE_DIR) + "/tests/data/unit_cube.stl", std::ios::binary);
    std::ofstream(stl, std::ios::binary) << in.rdbuf();
  }
  const Scene scene = arm_scene("[{type: mesh, file: " + stl + ", scale: [0.4, 0.6, 0.8], xyz: [0.6, 0.1, 0.3]}, "
                                "{type: sphere, radius: 0.2, xyz: [-0.6, 0.4, 1.0]}]");
  CollisionChecker original(scene);
  ASSERT_EQ(std::remove(stl.c_str()), 0);
  CollisionChecker copy(original);
  EXPECT_THROW(CollisionChecker{scene}, std::runtime_error);  // the file is gone
  ASSERT_EQ(copy.obstacle_count(), 2);
  const RobotConfiguration near = hover_configuration({0.2, 0.0, 1.25}, 0.3, Eigen::Vector2d(0.0, 0.4));
  const RobotConfiguration far = hover_configuration({-2.0, -2.0, 3.0}, 0.0, Eigen::Vector2d(0.0, 0.0));
  const ClosestPair before = original.closest_obstacle(near);
  for (const RobotConfiguration& x : {near, far}) {
    const ClosestPair a = original.closest_obstacle(x), b = copy.closest_obstacle(x);
    EXPECT_EQ(a.distance, b.distance);
    EXPECT_EQ(a.obstacle, b.obstacle);
    EXPECT_EQ(a.robot_part, b.robot_part);
    EXPECT_EQ(original.obstacle_separation(x), copy.obstacle_separation(x));
    EXPECT_EQ(original.self_separation(x), copy.self_separation(x));
  }
  EXPECT_GT(before.distance, 0.0);
  EXPECT_LT(before.distance, 0.6);
  // The copy's robot at `far`, the original's at `near`: each answers for its own.
  copy.closest_obstacle(far);
  EXPECT_EQ(original.closest_obstacle(near).distance, before.distance);
  EXPECT_EQ(copy.closest_obstacle(near).distance, before.distance);
}

TEST(Collision, MeshFilesAreCheckedWhenTheSceneIsRead) {
  try {
    arm_scene("[{type: mesh, file: no_such_mesh.stl, xyz: [0, 0, 0]}]");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("world.obstacles[0].file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot read the mesh file"), std::string::npos) << e.what();
  }
  // A file that is not a mesh: read when the checker is built, named in the error.
  const std::string not_mesh = std::string(AMFLAT_BINARY_DIR) + "/test_collision_not_a_mesh.stl";
  std::ofstream(not_mesh) << "this is not a mesh\n";
  const Scene bad = arm_scene("[{type: mesh, file: " + not_mesh + ", xyz: [0, 0, 0]}]");
  try {
    CollisionChecker checker(bad);
    FAIL() << "expected a runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not_a_mesh.stl"), std::string::npos) << e.what();
  }
  std::remove(not_mesh.c_str());
}

}  // namespace
}  // namespace amflat
