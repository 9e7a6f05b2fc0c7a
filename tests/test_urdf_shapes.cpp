// URDF collision geometry as exact shapes: a URDF robot's distances to obstacles and to itself
// agree with an independent computation (the URDF's own kinematics, written here, placing each
// <collision> directly; analytic point-to-shape distances against ball obstacles, plain FCL
// objects between robot shapes) to 1e-9; the optimizer's covering spheres contain the shapes;
// a link's real box passes where its old bounding capsule could not; bad shapes are named
// errors.
#include "amflat/collision/collision_checker.hpp"
#include "amflat/collision/triangle_mesh.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "cli_helpers.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

namespace amflat {
namespace {

namespace fs = std::filesystem;
using Pose = Eigen::Isometry3d;

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("amflat_test_urdf_shapes_" + name);
  fs::create_directories(dir);
  return dir.string() + "/";
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string triple(const Eigen::Vector3d& v) {
  char text[96];
  std::snprintf(text, sizeof text, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return text;
}

Pose pose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Pose X = Pose::Identity();
  X.linear() = rotation_from_rpy(rpy);
  X.translation() = xyz;
  return X;
}

// --- A robot written here twice: as URDF text for amflat, and as numbers for the test's
// own kinematics. ---

struct TestShape {
  Shape shape;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();  // <origin>
};

struct TestLink {
  std::vector<TestShape> shapes;
  Eigen::Vector3d joint_xyz = Eigen::Vector3d::Zero(), joint_rpy = Eigen::Vector3d::Zero();  // joint origin in the parent
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

struct TestRobot {
  Eigen::Vector3d base_com = Eigen::Vector3d::Zero();  // the base's <inertial><origin>
  std::vector<TestShape> base;
  std::vector<TestLink> links;
  Eigen::Vector3d tip_xyz = Eigen::Vector3d(0.1, 0, 0);
};

Shape box(double x, double y, double z) {
  Shape s;
  s.type = Shape::Type::Box;
  s.box_size = Eigen::Vector3d(x, y, z);
  return s;
}
Shape cylinder(double r, double l) {
  Shape s;
  s.type = Shape::Type::Cylinder;
  s.radius = r;
  s.length = l;
  return s;
}
Shape ball(double r) {
  Shape s;
  s.type = Shape::Type::Sphere;
  s.radius = r;
  return s;
}
Shape cube_mesh(const Eigen::Vector3d& scale) {
  Shape s;
  s.type = Shape::Type::Mesh;
  s.mesh_file = std::string(AMFLAT_SOURCE_DIR) + "/tests/data/unit_cube.stl";
  s.mesh_scale = scale;
  return s;
}

std::string geometry_xml(const Shape& s) {
  char text[400];
  switch (s.type) {
    case Shape::Type::Box: std::snprintf(text, sizeof text, "<box size=\"%s\"/>", triple(s.box_size).c_str()); break;
    case Shape::Type::Cylinder:
      std::snprintf(text, sizeof text, "<cylinder radius=\"%.17g\" length=\"%.17g\"/>", s.radius, s.length);
      break;
    case Shape::Type::Sphere: std::snprintf(text, sizeof text, "<sphere radius=\"%.17g\"/>", s.radius); break;
    default:
      std::snprintf(text, sizeof text, "<mesh filename=\"%s\" scale=\"%s\"/>", s.mesh_file.c_str(), triple(s.mesh_scale).c_str());
  }
  return text;
}

std::string collisions_xml(const std::vector<TestShape>& shapes) {
  std::string out;
  for (const TestShape& s : shapes)
    out += "<collision><origin xyz=\"" + triple(s.xyz) + "\" rpy=\"" + triple(s.rpy) + "\"/><geometry>" + geometry_xml(s.shape) +
           "</geometry></collision>";
  return out;
}

const char* kInertia = "<inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/>";

std::string urdf_of(const TestRobot& robot) {
  std::string u = "<?xml version=\"1.0\"?><robot name=\"shapes\"><link name=\"base\"><inertial><origin xyz=\"" +
                  triple(robot.base_com) + "\"/><mass value=\"1.5\"/>" +
                  "<inertia ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.03\"/></inertial>" +
                  collisions_xml(robot.base) + "</link>";
  std::string parent = "base";
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    const TestLink& l = robot.links[i];
    const std::string name = "l" + std::to_string(i + 1);
    u += "<link name=\"" + name + "\"><inertial><mass value=\"0.2\"/>" + kInertia + "</inertial>" + collisions_xml(l.shapes) +
         "</link><joint name=\"j" + std::to_string(i + 1) + "\" type=\"revolute\"><parent link=\"" + parent +
         "\"/><child link=\"" + name + "\"/><origin xyz=\"" + triple(l.joint_xyz) + "\" rpy=\"" + triple(l.joint_rpy) +
         "\"/><axis xyz=\"" + triple(l.axis) + "\"/><limit lower=\"-3\" upper=\"3\" effort=\"5\" velocity=\"3\"/></joint>";
    parent = name;
  }
  u += "<link name=\"tip\"/><joint name=\"tip_mount\" type=\"fixed\"><parent link=\"" + parent +
       "\"/><child link=\"tip\"/><origin xyz=\"" + triple(robot.tip_xyz) + "\"/></joint></robot>";
  return u;
}

// Box, cylinder, sphere and mesh shapes, off their links' axes and turned, on an arm whose
// joints turn about y, a slanted axis and z.
TestRobot shapes_robot() {
  TestRobot r;
  r.base_com = Eigen::Vector3d(0.01, -0.005, -0.02);
  r.base = {{box(0.4, 0.3, 0.08), {0, 0, 0}, {0, 0, 0.3}},
            {cylinder(0.12, 0.05), {0, 0, 0.06}, {0.1, 0, 0}},
            {ball(0.05), {0.2, 0.2, 0}, {0, 0, 0}}};
  TestLink l1;
  l1.joint_xyz = Eigen::Vector3d(0.05, 0, -0.06);
  l1.joint_rpy = Eigen::Vector3d(0, 0, 0.2);
  l1.axis = Eigen::Vector3d(0, 0, 1);
  l1.shapes = {{box(0.06, 0.04, 0.12), {0, 0, -0.06}, {0.2, 0.1, 0}}};
  TestLink l2;
  l2.joint_xyz = Eigen::Vector3d(0, 0, -0.12);
  l2.axis = Eigen::Vector3d(0, 1, 0);
  l2.shapes = {{cylinder(0.025, 0.3), {0.15, 0, 0}, {0, M_PI / 2, 0}}, {ball(0.035), {0.3, 0, 0}, {0, 0, 0}}};
  TestLink l3;
  l3.joint_xyz = Eigen::Vector3d(0.3, 0, 0);
  l3.joint_rpy = Eigen::Vector3d(0.1, -0.2, 0.3);
  l3.axis = Eigen::Vector3d(0.3, 0.9, 0.2);
  l3.shapes = {{cube_mesh({0.1, 0.04, 0.02}), {0.06, 0, 0}, {0, 0, 0.4}}, {box(0.02, 0.1, 0.01), {0.12, 0, 0}, {0.3, 0, 0}}};
  r.links = {l1, l2, l3};
  r.tip_xyz = Eigen::Vector3d(0.15, 0, 0);
  return r;
}

// The test's own kinematics: each shape's pose in W, straight from the URDF's numbers (the
// base_link frame at X_WB moved back by the CoM, then joint origin and turn about the axis).
std::vector<std::vector<Pose>> shape_poses(const TestRobot& robot, const RobotConfiguration& x) {
  Pose X_WB = Pose::Identity();
  X_WB.linear() = x.R_WB;
  X_WB.translation() = x.p_WB;
  Pose X_WC = X_WB * Eigen::Translation3d(-robot.base_com);
  std::vector<std::vector<Pose>> out(1 + robot.links.size());
  for (const TestShape& s : robot.base) out[0].push_back(X_WC * pose(s.xyz, s.rpy));
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    const TestLink& l = robot.links[i];
    X_WC = X_WC * pose(l.joint_xyz, l.joint_rpy) * Eigen::AngleAxisd(x.q[static_cast<Eigen::Index>(i)], l.axis.normalized());
    for (const TestShape& s : l.shapes) out[i + 1].push_back(X_WC * pose(s.xyz, s.rpy));
  }
  return out;
}

const std::vector<TestShape>& part_shapes(const TestRobot& robot, int part) {
  return part == 0 ? robot.base : robot.links[static_cast<std::size_t>(part - 1)].shapes;
}

// --- Independent distances: a point to each shape, exactly. ---

Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {  // Ericson, Real-Time Collision Detection 5.1.5
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Signed for the solids (negative inside), the surface distance for a mesh.
double point_distance(const Shape& s, const Pose& X_WS, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p = X_WS.inverse() * p_W;
  switch (s.type) {
    case Shape::Type::Sphere: return p.norm() - s.radius;
    case Shape::Type::Box: {
      const Eigen::Vector3d q = p.cwiseAbs() - 0.5 * s.box_size;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case Shape::Type::Cylinder: {
      const double dr = std::hypot(p.x(), p.y()) - s.radius, dz = std::abs(p.z()) - 0.5 * s.length;
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
    }
    default: {
      static std::map<std::string, TriangleMesh> meshes;  // read once per file (each test's scale is one)
      auto found = meshes.find(s.mesh_file);
      if (found == meshes.end()) found = meshes.emplace(s.mesh_file, load_triangle_mesh(s.mesh_file, s.mesh_scale)).first;
      const TriangleMesh& mesh = found->second;
      double d = std::numeric_limits<double>::infinity();
      for (const auto& t : mesh.triangles)
        d = std::min(d, (p - closest_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])).norm());
      return d;
    }
  }
}

// Plain FCL objects for robot shapes, placed by the test's kinematics.
std::shared_ptr<fcl::CollisionGeometryd> fcl_geometry(const Shape& s) {
  switch (s.type) {
    case Shape::Type::Box: return std::make_shared<fcl::Boxd>(s.box_size.x(), s.box_size.y(), s.box_size.z());
    case Shape::Type::Cylinder: return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
    case Shape::Type::Sphere: return std::make_shared<fcl::Sphered>(s.radius);
    default: {
      const TriangleMesh mesh = load_triangle_mesh(s.mesh_file, s.mesh_scale);
      auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> triangles;
      for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
      model->beginModel();
      model->addSubModel(mesh.vertices, triangles);
      model->endModel();
      return model;
    }
  }
}

double fcl_separation(const Shape& a, const Pose& X_a, const Shape& b, const Pose& X_b) {
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-12;
  fcl::DistanceResultd result;
  const auto ga = fcl_geometry(a), gb = fcl_geometry(b);
  // FCL has no mesh-first shape-shape pairs for a shape against a mesh: the mesh goes first.
  if (b.type == Shape::Type::Mesh && a.type != Shape::Type::Mesh)
    return fcl::distance(gb.get(), fcl::Transform3d(X_b.matrix()), ga.get(), fcl::Transform3d(X_a.matrix()), request, result);
  return fcl::distance(ga.get(), fcl::Transform3d(X_a.matrix()), gb.get(), fcl::Transform3d(X_b.matrix()), request, result);
}

// Writes robot.urdf and scene.yaml into dir.
void write_scene(const TestRobot& robot, const std::string& dir, const std::string& obstacles, const std::string& extra = "") {
  write_text(dir + "robot.urdf", urdf_of(robot));
  std::string q = "[0";
  for (std::size_t i = 1; i < robot.links.size(); ++i) q += ", 0";
  q += "]";
  const std::string text = "name: shapes\nrobot:\n  urdf: {file: robot.urdf, base_link: base, end_link: tip" + extra +
                           "}\n  limits: {thrust: [2, 60], tilt_max: 0.5, base_torque: [4, 4, 2]}\n"
                           "world:\n  bounds: {min: [-5, -5, -5], max: [5, 5, 5]}\n  clearance: 0.0\n" + obstacles +
                           "task:\n  start: {xyz: [0, 0, 3], q: " + q + "}\n  goal: {xyz: [1, 0, 3], q: " + q + "}\n";
  write_text(dir + "scene.yaml", text);
}

Scene scene_of(const TestRobot& robot, const std::string& dir, const std::string& obstacles, const std::string& extra = "") {
  write_scene(robot, dir, obstacles, extra);
  return load_scene_file(dir + "scene.yaml");
}

// Balls around the robot's workspace (the robot's base origin near the world origin).
struct Ball {
  Eigen::Vector3d c;
  double r;
};
const std::vector<Ball> kBalls = {{{0.45, 0.1, -0.1}, 0.08}, {{-0.3, 0.35, 0.0}, 0.1}, {{0.1, -0.4, -0.35}, 0.12},
                                  {{0.0, 0.0, -0.55}, 0.06}, {{0.3, 0.3, 0.25}, 0.05}, {{-0.25, -0.2, -0.3}, 0.07}};

std::string balls_yaml() {
  std::string out = "  obstacles:\n";
  for (const Ball& b : kBalls) {
    char line[200];
    std::snprintf(line, sizeof line, "    - {type: sphere, radius: %.17g, xyz: [%.17g, %.17g, %.17g]}\n", b.r, b.c.x(), b.c.y(),
                  b.c.z());
    out += line;
  }
  return out;
}

RobotConfiguration random_configuration(std::mt19937& rng, int k) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotConfiguration x;
  x.p_WB = 0.15 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  x.R_WB = rotation_from_rpy(Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), M_PI * u(rng)));
  x.q = Eigen::VectorXd(k);
  for (int i = 0; i < k; ++i) x.q[i] = 2.5 * u(rng);
  return x;
}

TEST(UrdfShapes, ReadIntoThePartsFrames) {
  const TestRobot robot = shapes_robot();
  const Scene scene = scene_of(robot, scratch("read"), "");
  ASSERT_EQ(scene.robot.base.shapes.size(), 3u);
  ASSERT_EQ(scene.robot.arm.links.size(), 3u);
  EXPECT_EQ(scene.robot.arm.links[1].shapes.size(), 2u);
  EXPECT_EQ(scene.robot.arm.links[2].shapes[0].shape.type, Shape::Type::Mesh);
  EXPECT_EQ(scene.robot.arm.links[2].shapes[0].name, "link 'l3' <collision>[0]");
  // The base's box in B: base_link moved back by the CoM.
  EXPECT_LT((scene.robot.base.shapes[0].p - (-robot.base_com)).norm(), 1e-15);
  // With collision: capsules, the old geometry alone.
  const Scene capsules = scene_of(robot, scratch("read_capsules"), "", ", collision: capsules");
  EXPECT_TRUE(capsules.robot.base.shapes.empty());
  for (const LinkDescription& link : capsules.robot.arm.links) EXPECT_TRUE(link.shapes.empty());
  EXPECT_EQ(capsules.robot.arm.links[1].radius, scene.robot.arm.links[1].radius);
}

// Every part's distance to every ball, at 300 configurations, against the analytic distance
// of the ball's centre from each shape placed by the test's own kinematics.
TEST(UrdfShapes, ObstacleDistancesMatchAnIndependentComputation) {
  const TestRobot robot = shapes_robot();
  const Scene scene = scene_of(robot, scratch("obstacles"), balls_yaml());
  CollisionChecker checker(scene);
  const int k = static_cast<int>(robot.links.size());
  std::mt19937 rng(7);
  int compared = 0, overlaps = 0, mesh_nearest = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const RobotConfiguration x = random_configuration(rng, k);
    const auto poses = shape_poses(robot, x);
    double least = std::numeric_limits<double>::infinity();
    for (int part = 0; part <= k; ++part)
      for (std::size_t o = 0; o < kBalls.size(); ++o) {
        double expected = std::numeric_limits<double>::infinity();
        bool mesh = false;
        const auto& shapes = part_shapes(robot, part);
        for (std::size_t s = 0; s < shapes.size(); ++s) {
          const double d = point_distance(shapes[s].shape, poses[static_cast<std::size_t>(part)][s], kBalls[o].c) - kBalls[o].r;
          if (d < expected) expected = d, mesh = shapes[s].shape.type == Shape::Type::Mesh;
        }
        least = std::min(least, expected);
        std::vector<ClosestPair> out;
        const bool apart = checker.pair_separations(x, {{part, static_cast<int>(o), false}}, out);
        if (!apart) {
          ++overlaps;
          EXPECT_LT(expected, 1e-9) << "part " << part << " ball " << o << " trial " << trial;
          continue;
        }
        ASSERT_GT(expected, -1e-9) << "part " << part << " ball " << o << " trial " << trial;
        EXPECT_NEAR(out[0].distance, expected, 1e-9) << "part " << part << " ball " << o << " trial " << trial;
        worst = std::max(worst, std::abs(out[0].distance - expected));
        // The nearest points lie on the part and on the ball.
        EXPECT_NEAR((out[0].point_other_W - kBalls[o].c).norm(), kBalls[o].r, 1e-6) << "part " << part << " mesh " << mesh;
        const std::size_t nearest = static_cast<std::size_t>(
            std::min_element(shapes.begin(), shapes.end(), [&](const TestShape& a, const TestShape& b) {
              const auto& P = poses[static_cast<std::size_t>(part)];
              return point_distance(a.shape, P[static_cast<std::size_t>(&a - shapes.data())], kBalls[o].c) <
                     point_distance(b.shape, P[static_cast<std::size_t>(&b - shapes.data())], kBalls[o].c);
            }) - shapes.begin());
        EXPECT_NEAR(point_distance(shapes[nearest].shape, poses[static_cast<std::size_t>(part)][nearest], out[0].point_robot_W), 0.0,
                    1e-6);
        ++compared;
        mesh_nearest += mesh;
      }
    const double separation = checker.obstacle_separation(x);
    if (least > 1e-9) {
      EXPECT_NEAR(separation, least, 1e-9) << trial;
      EXPECT_NEAR(checker.closest_obstacle(x).distance, least, 1e-9) << trial;
      EXPECT_FALSE(checker.clear_by(x, least + 1e-7));
      if (checker.self_separation(x) > 0.0) {  // clear_by checks the self pairs too
        EXPECT_TRUE(checker.clear_by(x, least - 1e-7));
      }
    } else if (least < -1e-6) {
      EXPECT_LT(separation, 0.0) << trial;  // an overlap, -1
      EXPECT_TRUE(checker.in_collision(x));
    }
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GT(overlaps, 20);       // the random configurations reach into the balls
  EXPECT_GT(mesh_nearest, 100);  // and the mesh is often the nearest shape of link 3
  char shown[32];
  std::snprintf(shown, sizeof shown, "%.3g", worst);
  RecordProperty("worst_difference", shown);
}

// Self pairs between real shapes, against plain FCL objects placed by the test's kinematics.
TEST(UrdfShapes, SelfDistancesMatchAnIndependentComputation) {
  const TestRobot robot = shapes_robot();
  const Scene scene = scene_of(robot, scratch("self"), "");
  CollisionChecker checker(scene);
  const std::vector<PartObstaclePair> pairs = checker.self_pairs();
  ASSERT_EQ(pairs.size(), 3u);  // base-l2, base-l3, l1-l3
  std::mt19937 rng(8);
  int compared = 0, overlaps = 0;
  for (int trial = 0; trial < 250; ++trial) {
    const RobotConfiguration x = random_configuration(rng, 3);
    const auto poses = shape_poses(robot, x);
    double least = std::numeric_limits<double>::infinity();
    for (const PartObstaclePair& pair : pairs) {
      double expected = std::numeric_limits<double>::infinity();
      const auto &a = part_shapes(robot, pair.part), &b = part_shapes(robot, pair.other_part);
      for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t j = 0; j < b.size(); ++j)
          expected = std::min(expected, fcl_separation(a[i].shape, poses[static_cast<std::size_t>(pair.part)][i], b[j].shape,
                                                       poses[static_cast<std::size_t>(pair.other_part)][j]));
      least = std::min(least, expected);
      std::vector<ClosestPair> out;
      if (!checker.pair_separations(x, {pair}, out)) {
        ++overlaps;
        EXPECT_LT(expected, 1e-9);
        continue;
      }
      EXPECT_NEAR(out[0].distance, expected, 1e-9) << pair.part << "-" << pair.other_part << " trial " << trial;
      ++compared;
    }
    if (least > 1e-9) {
      EXPECT_NEAR(checker.self_separation(x), least, 1e-9);
      EXPECT_NEAR(checker.closest_self(x).distance, least, 1e-9);
    } else if (least < -1e-6) {
      EXPECT_LT(checker.self_separation(x), 0.0);
    }
  }
  EXPECT_GT(compared, 400);
  EXPECT_GT(overlaps, 5);
}

// The optimizer's rows: each link's covering spheres contain its shapes, so the spheres'
// separation (centre less radius) is never above the link's exact one.
TEST(UrdfShapes, CoveringSpheresAreConservative) {
  const TestRobot robot = shapes_robot();
  const Scene scene = scene_of(robot, scratch("spheres"), balls_yaml());
  CollisionChecker checker(scene);
  std::mt19937 rng(9);
  int rows = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const RobotConfiguration x = random_configuration(rng, 3);
    for (int link = 1; link <= 3; ++link)
      for (std::size_t o = 0; o < kBalls.size(); ++o) {
        std::vector<ClosestPair> exact;
        if (!checker.pair_separations(x, {{link, static_cast<int>(o), false}}, exact)) continue;
        double spheres = std::numeric_limits<double>::infinity();
        for (int j = 0; j < checker.sphere_count(link); ++j) {
          std::vector<ClosestPair> out;
          if (!checker.pair_separations(x, {{link, static_cast<int>(o), false, -1, j}}, out)) continue;  // centre inside
          spheres = std::min(spheres, out[0].distance);
          ++rows;
        }
        if (std::isfinite(spheres)) {
          EXPECT_LE(spheres, exact[0].distance + 1e-9) << link << " " << o;
        }
      }
  }
  EXPECT_GT(rows, 1000);
}

// shape_spheres: every point of a shape lies in one of its spheres, and they reach at most
// `overshoot` beyond the shape's cells.
TEST(UrdfShapes, ShapeSpheresContainTheirShapes) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TriangleMesh mesh = load_triangle_mesh(std::string(AMFLAT_SOURCE_DIR) + "/tests/data/unit_cube.stl", {0.3, 0.05, 0.02});
  for (const Shape& s : {box(0.3, 0.04, 0.04), box(0.3, 0.3, 0.01), box(0.05, 0.05, 0.05), cylinder(0.02, 0.4), cylinder(0.2, 0.02),
                         ball(0.03), cube_mesh({0.3, 0.05, 0.02})}) {
    double overshoot = 0.0;
    const std::vector<CoveringSphere> spheres = shape_spheres(s, s.type == Shape::Type::Mesh ? &mesh : nullptr, &overshoot);
    ASSERT_FALSE(spheres.empty());
    EXPECT_LE(static_cast<int>(spheres.size()), kMaxShapeSpheres);
    for (int n = 0; n < 4000; ++n) {
      Eigen::Vector3d p(u(rng), u(rng), u(rng));
      // A point of the shape: inside a box or cylinder (on its surface for every tenth), in the
      // ball, on one of the mesh's triangles.
      if (s.type == Shape::Type::Box) {
        if (n % 10 == 0) p[n / 10 % 3] = p[n / 10 % 3] < 0 ? -1.0 : 1.0;
        p = p.cwiseProduct(0.5 * s.box_size);
      } else if (s.type == Shape::Type::Cylinder) {
        if (std::hypot(p.x(), p.y()) > 1.0) continue;
        if (n % 10 == 0) p.head<2>().normalize();
        p = Eigen::Vector3d(s.radius * p.x(), s.radius * p.y(), 0.5 * s.length * p.z());
      } else if (s.type == Shape::Type::Sphere) {
        if (p.norm() > 1.0) continue;
        p *= s.radius;
      } else {
        const auto& t = mesh.triangles[static_cast<std::size_t>(n) % mesh.triangles.size()];
        double a = 0.5 * (u(rng) + 1.0), b = 0.5 * (u(rng) + 1.0);
        if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
        p = mesh.vertices[t[0]] + a * (mesh.vertices[t[1]] - mesh.vertices[t[0]]) + b * (mesh.vertices[t[2]] - mesh.vertices[t[0]]);
      }
      bool inside = false;
      for (const CoveringSphere& c : spheres) inside = inside || (p - c.centre).norm() <= c.radius + 1e-12;
      EXPECT_TRUE(inside) << to_string(s.type) << " point " << p.transpose();
      if (!inside) break;
    }
    // Each sphere's farthest reach along the axes beyond the shape's bounding box.
    Eigen::Vector3d half = s.type == Shape::Type::Box        ? Eigen::Vector3d(0.5 * s.box_size)
                           : s.type == Shape::Type::Cylinder ? Eigen::Vector3d(s.radius, s.radius, 0.5 * s.length)
                           : s.type == Shape::Type::Sphere   ? Eigen::Vector3d::Constant(s.radius)
                                                             : Eigen::Vector3d(0.15, 0.025, 0.01);
    for (const CoveringSphere& c : spheres)
      for (int axis = 0; axis < 3; ++axis)
        EXPECT_LE(std::abs(c.centre[axis]) + c.radius - half[axis], overshoot + 1e-12) << to_string(s.type);
  }
  // A bar is covered tightly, a ball exactly.
  double overshoot = 1.0;
  shape_spheres(box(0.3, 0.04, 0.04), nullptr, &overshoot);
  EXPECT_LT(overshoot, 0.016);
  shape_spheres(ball(0.03), nullptr, &overshoot);
  EXPECT_EQ(overshoot, 0.0);
}

// A copy shares the robot's meshes: it answers as the original with the mesh file gone.
TEST(UrdfShapes, CopiesShareTheRobotsMeshes) {
  const std::string dir = scratch("copy");
  fs::copy_file(std::string(AMFLAT_SOURCE_DIR) + "/tests/data/unit_cube.stl", dir + "cube.stl", fs::copy_options::overwrite_existing);
  TestRobot robot = shapes_robot();
  robot.links[2].shapes[0].shape.mesh_file = dir + "cube.stl";
  const Scene scene = scene_of(robot, dir, balls_yaml());
  CollisionChecker checker(scene);
  fs::remove(dir + "cube.stl");
  CollisionChecker copy(checker);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const RobotConfiguration x = random_configuration(rng, 3);
    EXPECT_EQ(copy.obstacle_separation(x), checker.obstacle_separation(x));
    EXPECT_EQ(copy.self_separation(x), checker.self_separation(x));
  }
}

// --- Shipped scenes where the real shapes pass and the old bounding capsules do not. ---

std::string shipped(const std::string& name) { return std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name; }

// A shipped URDF scene read with robot.urdf.collision: capsules (the geometry before the real
// shapes), from its own folder so that its URDF path still resolves.
Scene with_capsules(const std::string& name) {
  std::ifstream in(shipped(name));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string end = "end_link: tool}";
  const std::size_t at = s.find(end);
  EXPECT_NE(at, std::string::npos);
  s.replace(at, end.size(), "end_link: tool, collision: capsules}");
  return parse_scene(s, shipped("capsules_" + name));
}

struct Passage {
  const char* scene;
  int part;  // the part whose real shape passes where its capsule does not
};

class RealShapesPass : public ::testing::TestWithParam<Passage> {};

TEST_P(RealShapesPass, WhereTheBoundingCapsuleWouldNot) {
  const Passage p = GetParam();
  const Scene scene = load_scene_file(shipped(p.scene));
  const Scene capsules = with_capsules(p.scene);
  const double clearance = scene.world.clearance;
  const RobotConfiguration goal = hover_configuration(scene.task.goal.xyz_W, scene.task.goal.yaw, scene.task.goal.q);
  CollisionChecker real(scene), old(capsules);
  // At the goal the real shapes keep the clearance, the passing part with room to spare; the
  // capsule of the same part cuts into an obstacle.
  EXPECT_TRUE(real.clear_by(goal, clearance));
  EXPECT_FALSE(old.clear_by(goal, clearance));
  auto part_distance = [&](CollisionChecker& checker) {
    double least = std::numeric_limits<double>::infinity();
    for (int o = 0; o < checker.obstacle_count(); ++o) {
      std::vector<ClosestPair> out;
      least = std::min(least, checker.pair_separations(goal, {{p.part, o, false}}, out) ? out[0].distance : -1.0);
    }
    return least;
  };
  const double exact = part_distance(real), capsule = part_distance(old);
  EXPECT_GT(exact, clearance + 0.03);
  EXPECT_LT(capsule, 0.0);  // overlapping
  RecordProperty("goal_clearance_real", std::to_string(exact));

  // The plan is feasible, the old geometry refuses the task, and the plan's dense trajectory
  // goes where the capsule could not.
  PlanOptions options;
  options.track = false;
  const PlanResult plan = plan_trajectory(scene, options);
  ASSERT_TRUE(plan.feasible) << plan.stage << ": " << plan.failure;
  ASSERT_TRUE(plan.audit);
  // The old geometry: a task point in collision (the planner throws), or no plan.
  std::string refusal;
  try {
    const PlanResult old_plan = plan_trajectory(capsules, options);
    EXPECT_FALSE(old_plan.feasible);
    refusal = old_plan.failure;
  } catch (const std::exception& e) {
    refusal = e.what();
  }
  // (with capsules these robots even meet themselves at a task point: the paddle's capsule
  // and the base's bounding sphere, the claw's capsule and the base)
  EXPECT_TRUE(refusal.find("collision") != std::string::npos || refusal.find("collides") != std::string::npos) << refusal;
  RecordProperty("capsules_refused", refusal);
  double least_real = std::numeric_limits<double>::infinity(), least_old = least_real;
  for (std::size_t i = 0; i < plan.samples.size(); i += 5) {
    const TrajectorySample& x = plan.samples[i];
    const RobotConfiguration c{x.p_WB, rotation_from_rpy(x.rpy), x.q};
    least_real = std::min(least_real, real.obstacle_separation(c));
    least_old = std::min(least_old, old.obstacle_separation(c));
  }
  EXPECT_GE(least_real, clearance - 1e-6);
  EXPECT_LT(least_old, 0.0);
}

INSTANTIATE_TEST_SUITE_P(ShippedUrdfScenes, RealShapesPass,
                         ::testing::Values(Passage{"urdf_paddle_slot.yaml", 2}, Passage{"urdf_claw_pole.yaml", 2}));

// --- Named errors for bad shapes. ---

std::string error_of(const std::string& collision, const std::string& name) {
  TestRobot robot = shapes_robot();
  std::string urdf = urdf_of(robot);
  const std::string l2 = collisions_xml(robot.links[1].shapes);
  urdf.replace(urdf.find(l2), l2.size(), collision);
  const std::string dir = scratch("error_" + name);
  write_text(dir + "robot.urdf", urdf);
  write_text(dir + "scene.yaml", "name: t\nrobot:\n  urdf: {file: robot.urdf, base_link: base, end_link: tip}\n"
                                 "  limits: {thrust: [2, 60], tilt_max: 0.5, base_torque: [4, 4, 2]}\n"
                                 "world: {bounds: {min: [-5, -5, 0], max: [5, 5, 4]}}\n"
                                 "task:\n  start: {xyz: [0, 0, 1], q: [0, 0, 0]}\n  goal: {xyz: [1, 0, 1], q: [0, 0, 0]}\n");
  try {
    load_scene_file(dir + "scene.yaml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}

std::string collision(const std::string& geometry) { return "<collision><geometry>" + geometry + "</geometry></collision>"; }

TEST(UrdfShapes, BadShapesAreNamedErrors) {
  const std::string file = "robot.urdf: ";
  std::string e = error_of(collision("<box size=\"0.1 0 0.1\"/>"), "box");
  EXPECT_NE(e.find(file + "link 'l2' <collision><box size>: every edge must be > 0 (got 0.1 0 0.1)"), std::string::npos) << e;
  e = error_of(collision("<box size=\"0.1 0.1 -0.2\"/>"), "box_negative");
  EXPECT_NE(e.find("link 'l2' <collision><box size>: every edge must be > 0"), std::string::npos) << e;
  e = error_of(collision("<cylinder radius=\"-0.01\" length=\"0.2\"/>"), "cylinder_radius");
  EXPECT_NE(e.find(file + "link 'l2' <collision><cylinder radius>: must be > 0 (got -0.01)"), std::string::npos) << e;
  e = error_of(collision("<cylinder radius=\"0.01\" length=\"0\"/>"), "cylinder_length");
  EXPECT_NE(e.find(file + "link 'l2' <collision><cylinder length>: must be > 0 (got 0)"), std::string::npos) << e;
  e = error_of(collision("<sphere radius=\"0\"/>"), "sphere");
  EXPECT_NE(e.find(file + "link 'l2' <collision><sphere radius>: must be > 0 (got 0)"), std::string::npos) << e;
  // The second of two <collision>s is named by its index.
  e = error_of(collision("<sphere radius=\"0.02\"/>") + collision("<sphere radius=\"-1\"/>"), "second");
  EXPECT_NE(e.find(file + "link 'l2' <collision>[1]<sphere radius>: must be > 0 (got -1)"), std::string::npos) << e;
  e = error_of(collision("<mesh filename=\"no_such_arm.stl\"/>"), "mesh");
  EXPECT_NE(e.find(file + "link 'l2' <collision><mesh>:"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_arm.stl"), std::string::npos) << e;
  e = error_of(collision("<mesh filename=\"" + std::string(AMFLAT_SOURCE_DIR) + "/tests/data/unit_cube.stl\" scale=\"1 0 1\"/>"),
               "mesh_scale");
  EXPECT_NE(e.find(file + "link 'l2' <collision><mesh scale>: every factor must be > 0"), std::string::npos) << e;
  e = error_of(collision("<mesh filename=\"package://arm/l2.stl\"/>"), "package");
  EXPECT_NE(e.find("'package://arm/l2.stl': package:// paths"), std::string::npos) << e;
  // A valid replacement reads.
  EXPECT_EQ(error_of(collision("<box size=\"0.1 0.1 0.1\"/>"), "valid"), "no error");
}

TEST(UrdfShapes, CollisionFieldIsShapesOrCapsules) {
  const std::string dir = scratch("field");
  write_text(dir + "robot.urdf", urdf_of(shapes_robot()));
  write_text(dir + "scene.yaml", "name: t\nrobot:\n  urdf: {file: robot.urdf, base_link: base, end_link: tip, collision: cones}\n"
                                 "  limits: {thrust: [2, 60], tilt_max: 0.5, base_torque: [4, 4, 2]}\n"
                                 "world: {bounds: {min: [-5, -5, 0], max: [5, 5, 4]}}\n"
                                 "task:\n  start: {xyz: [0, 0, 1], q: [0, 0, 0]}\n  goal: {xyz: [1, 0, 1], q: [0, 0, 0]}\n");
  const testing::CommandResult r = testing::run_amflat("plan " + dir + "scene.yaml --out " + dir + "out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("robot.urdf.collision: must be 'shapes' or 'capsules' (got 'cones')"), std::string::npos) << r.output;
}

TEST(UrdfShapes, BadShapeExitsWithTwo) {
  TestRobot robot = shapes_robot();
  robot.links[0].shapes[0].shape.box_size.y() = 0.0;
  const std::string dir = scratch("cli");
  write_scene(robot, dir, "");
  const testing::CommandResult r = testing::run_amflat("plan " + dir + "scene.yaml --out " + dir + "out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("robot.urdf: link 'l1' <collision><box size>: every edge must be > 0 (got 0.06 0 0.12)"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace amflat
