// Signed distances of every robot-part / obstacle shape pair, against hand computation.
//
// Every expected value below is worked out by hand in the comment next to it. Tolerances:
// - penetration depths (FCL's EPA through libccd, which stops when its bounds on the depth are
//   within the 1e-6 m tolerance): two-sided, kDepth;
// - separated distances (GJK): GJK returns the distance of a point of the Minkowski difference,
//   so never less than the true distance (checked to kSeparated = 1e-7 m), but with the
//   DistanceRequest tolerance the checker leaves at FCL's default (stop when an iteration
//   improves by less than 1e-6 m) it stops up to 2.5e-4 m too far on curved shapes (a ball
//   0.04 under a box face reads 0.0402525): bounded above by kGjkSlack here, and the exact
//   values are asserted in SeparatedDistancesAreExact (once a bug, fixed);
// - box / box distances (GJK on polytopes terminates on the exact face): two-sided 1e-7.
// Witness points: exact along the contact normal for boxes, otherwise within kGjkSlack along it
// and kGjkPoint across it (the simplex GJK stops on is that far from the touching feature).
#include "amflat/collision/collision_checker.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace amflat {
namespace {

constexpr double kSeparated = 1e-7;   // m, exact separated distances (lower bound for GJK)
constexpr double kGjkSlack = 3e-4;    // m, how far above the true distance GJK may stop
constexpr double kDepth = 1e-6;       // m, penetration depths
constexpr double kNormal = 1e-6;      // m, box witness points along the contact normal
constexpr double kGjkPoint = 3e-3;    // m, GJK witness points (separated)
constexpr double kExactPoint = 1e-5;  // m, witness points once GJK converges (after the fix)
constexpr double kTangentPen = 2e-4;  // m, EPA witness points (penetrating)
constexpr double kTouch = 1e-4;       // m, the "touching-close" gap
constexpr double kPi = 3.14159265358979323846;

// A signed distance against its hand value: a penetration to kDepth; a separation at least the
// hand value (to 1e-7) and at most kGjkSlack more.
#define EXPECT_DISTANCE(actual, expected)                                                           \
  do {                                                                                              \
    const double actual_ = (actual), expected_ = (expected);                                        \
    if (expected_ < 0) {                                                                            \
      EXPECT_NEAR(actual_, expected_, kDepth) << #actual;                                           \
    } else {                                                                                        \
      EXPECT_GE(actual_, expected_ - kSeparated) << #actual << " (hand value " << expected_ << ")"; \
      EXPECT_LE(actual_, expected_ + kGjkSlack) << #actual << " (hand value " << expected_ << ")";  \
    }                                                                                               \
  } while (0)

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string vec(const Eigen::Vector3d& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

// "{type: ..., xyz: [...], rpy: [...]}" for an obstacle; `shape` holds the type and dimensions.
std::string obstacle(const std::string& shape, const Eigen::Vector3d& xyz,
                     const Eigen::Vector3d& rpy = Eigen::Vector3d::Zero()) {
  return "{" + shape + ", xyz: " + vec(xyz) + ", rpy: " + vec(rpy) + "}";
}
std::string list(const std::vector<std::string>& items) {
  std::string s = "[";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s + "]";
}

// One DH link (distal DH) with a collision capsule of `radius`.
struct Link {
  double a = 0.0, d = 0.0, alpha = 0.0, radius = 0.02;
};

// A robot with the given base collision shape (a YAML shape map), an arm of `links` mounted at
// mount_xyz / mount_rpy in B (no arm when empty: k = 0) and the given obstacles (a YAML list).
Scene make_scene(const std::string& base_shape, const std::string& obstacles, const std::vector<Link>& links = {},
                 const Eigen::Vector3d& mount_xyz = Eigen::Vector3d::Zero(),
                 const Eigen::Vector3d& mount_rpy = Eigen::Vector3d::Zero()) {
  std::string arm, q = "[]";
  if (!links.empty()) {
    arm = "  arm:\n    mount: {xyz: " + vec(mount_xyz) + ", rpy: " + vec(mount_rpy) + "}\n    links:\n";
    q = "[";
    for (std::size_t i = 0; i < links.size(); ++i) {
      const Link& l = links[i];
      arm += "      - {dh: {a: " + num(l.a) + ", d: " + num(l.d) + ", alpha: " + num(l.alpha) + "}, mass: 0.2, com: [" +
             num(-l.a / 2) + ", 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: " + num(l.radius) +
             ", limits: {q: [-3.5, 3.5], dq: 4, tau: 6}}\n";
      q += (i ? ", 0" : "0");
    }
    q += "]";
  }
  return parse_scene(R"(
name: pairs
robot:
  base: {mass: 2.0, inertia: [0.03, 0.03, 0.05], collision: )" + base_shape + R"(}
  limits: {thrust: [2, 80], tilt_max: 0.6, base_torque: [4, 4, 2]}
)" + arm + R"(world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}
  obstacles: )" + obstacles + R"(
task:
  start: {xyz: [0, 0, 0], q: )" + q + R"(}
  goal: {xyz: [1, 0, 0], q: )" + q + R"(}
)",
                     "<pairs>");
}

RobotConfiguration level(const Eigen::Vector3d& p, double yaw = 0.0, const Eigen::VectorXd& q = Eigen::VectorXd()) {
  return hover_configuration(p, yaw, q);
}
Eigen::VectorXd joints(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

void expect_point(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol, const char* what) {
  EXPECT_LE((actual - expected).norm(), tol)
      << what << ": got " << actual.transpose() << ", expected " << expected.transpose();
}

// ---------------------------------------------------------------------------------------------
// 1. Base shape x obstacle shape, face-on along +x and along +z.
//
// Base shapes (centred at the base origin, in base axes; base level, so base axes = world axes):
//   sphere r 0.5; box 0.6 x 0.4 x 0.2; cylinder r 0.3, length 0.2 (axis z); capsule r 0.1,
//   length 0.4 (axis z, caps centred at z = +-0.2, so it reaches z = +-0.3).
// Obstacles: box 1 x 1 x 1; sphere r 0.25; cylinder r 0.2, length 0.6; capsule r 0.15, length 0.5
//   (axes z; the capsule reaches +-0.4).
// The obstacle's centre is placed on the line through the base origin along the direction n
// (+x or +z) at e_base + e_obstacle + g, where e is each shape's extent along n: the two
// supporting planes normal to n are then g apart, and the nearest-point set is every pair
// (p, p + g n) with p on the base's supporting face and p's tangential coordinates in the
// overlap of the two contact patches (a point, a segment, a rectangle or a disk). For g < 0 the
// penetration depth is |g| in every pair here: when one shape is a sphere or capsule (a core
// swept by a ball of radius r) the depth is r - dist(core, other) = |g| exactly; for box / box,
// box / cylinder and cylinder / cylinder the overlap across n (>= 0.35 m) exceeds 0.05 m, so
// the shortest separating translation is along n.
// ---------------------------------------------------------------------------------------------

struct Patch {  // contact patch on the supporting face, in the two tangential coordinates
  bool disk = false;
  double a = 0.0, b = 0.0;  // rectangle half-extents, or the disk radius in a
  bool contains(double t0, double t1, double tol) const {
    if (disk) return std::hypot(t0, t1) <= a + tol;
    return std::abs(t0) <= a + tol && std::abs(t1) <= b + tol;
  }
};
Patch rect(double a, double b) { return {false, a, b}; }
Patch disk(double r) { return {true, r, 0.0}; }
const Patch kPointPatch = rect(0.0, 0.0);

struct PairShape {
  const char* name;
  std::string yaml;  // base: a shape map; obstacle: "type: ..., dims"
  double ex;         // extent along x
  Patch px;          // patch on the x face, in (y, z)
  double ez;         // extent along z
  Patch pz;          // patch on the z face, in (x, y)
};

const std::vector<PairShape>& base_shapes() {
  static const std::vector<PairShape> s = {
      {"Sphere", "{type: sphere, radius: 0.5}", 0.5, kPointPatch, 0.5, kPointPatch},
      {"Box", "{type: box, size: [0.6, 0.4, 0.2]}", 0.3, rect(0.2, 0.1), 0.1, rect(0.3, 0.2)},
      {"Cylinder", "{type: cylinder, radius: 0.3, length: 0.2}", 0.3, rect(0.0, 0.1), 0.1, disk(0.3)},
      {"Capsule", "{type: capsule, radius: 0.1, length: 0.4}", 0.1, rect(0.0, 0.2), 0.3, kPointPatch},
  };
  return s;
}
const std::vector<PairShape>& obstacle_shapes() {
  static const std::vector<PairShape> s = {
      {"Box", "type: box, size: [1, 1, 1]", 0.5, rect(0.5, 0.5), 0.5, rect(0.5, 0.5)},
      {"Sphere", "type: sphere, radius: 0.25", 0.25, kPointPatch, 0.25, kPointPatch},
      {"Cylinder", "type: cylinder, radius: 0.2, length: 0.6", 0.2, rect(0.0, 0.3), 0.3, disk(0.2)},
      {"Capsule", "type: capsule, radius: 0.15, length: 0.5", 0.15, rect(0.0, 0.25), 0.4, kPointPatch},
  };
  return s;
}

class BasePair : public ::testing::TestWithParam<std::tuple<int, int>> {
 protected:
  // Base at p (level, yaw 0); obstacle centre along axis n (0 = x, 2 = z) with gap g.
  void check(int axis, double g) {
    const PairShape& b = base_shapes()[std::get<0>(GetParam())];
    const PairShape& o = obstacle_shapes()[std::get<1>(GetParam())];
    const double eb = axis == 0 ? b.ex : b.ez, eo = axis == 0 ? o.ex : o.ez;
    const Eigen::Vector3d n = Eigen::Vector3d::Unit(axis);
    const int t0 = axis == 0 ? 1 : 0, t1 = axis == 0 ? 2 : 1;  // tangential coordinates
    const Patch& pb = axis == 0 ? b.px : b.pz;
    const Patch& po = axis == 0 ? o.px : o.pz;
    const Eigen::Vector3d p(0.5, -1.0, 2.0);
    const Scene scene = make_scene(b.yaml, list({obstacle(o.yaml, p + (eb + eo + g) * n)}));
    CollisionChecker checker(scene);
    const RobotConfiguration x = level(p);
    SCOPED_TRACE(std::string(b.name) + " base vs " + o.name + " along " + (axis == 0 ? "x" : "z") + ", gap " + num(g));
    const ClosestPair c = checker.closest_obstacle(x);
    ASSERT_TRUE(c.found);
    EXPECT_EQ(c.robot_part, 0);
    EXPECT_EQ(c.obstacle, 0);
    EXPECT_EQ(c.other_part, -1);
    const bool pen = g < 0;
    EXPECT_DISTANCE(c.distance, g);
    // The robot's witness point on its supporting face (n . (point - p) = e_base), the
    // obstacle's g further along n, both inside the overlap of the two patches.
    const Eigen::Vector3d r = c.point_robot_W - p, s = c.point_other_W - p;
    EXPECT_NEAR(r.dot(n), eb, kGjkSlack);
    EXPECT_NEAR(s.dot(n), eb + g, kGjkSlack);
    const double tt = pen ? kTangentPen : kGjkPoint;
    EXPECT_TRUE(pb.contains(r[t0], r[t1], tt) && po.contains(r[t0], r[t1], tt)) << r.transpose();
    EXPECT_LE((s - r - g * n).norm(), pen ? kTangentPen : kGjkPoint) << (s - r).transpose();
    EXPECT_EQ(checker.in_collision(x), pen);
  }
};

TEST_P(BasePair, SeparatedAlongX) { check(0, 0.1); }
TEST_P(BasePair, TouchingCloseAlongX) { check(0, kTouch); }
TEST_P(BasePair, PenetratingAlongX) { check(0, -0.05); }
TEST_P(BasePair, SeparatedAlongZ) { check(2, 0.1); }
TEST_P(BasePair, TouchingCloseAlongZ) { check(2, kTouch); }
TEST_P(BasePair, PenetratingAlongZ) { check(2, -0.05); }

INSTANTIATE_TEST_SUITE_P(AllShapes, BasePair, ::testing::Combine(::testing::Range(0, 4), ::testing::Range(0, 4)),
                         [](const ::testing::TestParamInfo<std::tuple<int, int>>& param_info) {
                           return std::string(base_shapes()[std::get<0>(param_info.param)].name) + "Base" +
                                  obstacle_shapes()[std::get<1>(param_info.param)].name + "Obstacle";
                         });

// Rotated obstacles. A unit cube yawed by 45 degrees presents a vertical edge to the base: its
// corners lie sqrt(2)/2 from its centre, so with the centre at (c, 0, 0) from the base origin the
// edge is the line x = c - sqrt(2)/2, y = 0, |z| <= 0.5.
TEST(CollisionPairs, YawedBoxEdgeAgainstEveryBase) {
  const double h = std::sqrt(0.5), c = 1.3;
  const Eigen::Vector3d p(-0.3, 0.4, 1.0);
  const std::string cube = obstacle("type: box, size: [1, 1, 1]", p + Eigen::Vector3d(c, 0, 0), {0, 0, kPi / 4});
  // Base +x extent and the z range of its +x supporting set (the edge meets it there).
  struct Case {
    int base;
    double e, zmax;
  };
  for (const Case& k : {Case{0, 0.5, 0.0}, Case{1, 0.3, 0.1}, Case{2, 0.3, 0.1}, Case{3, 0.1, 0.2}}) {
    SCOPED_TRACE(base_shapes()[k.base].name);
    CollisionChecker checker(make_scene(base_shapes()[k.base].yaml, list({cube})));
    const ClosestPair r = checker.closest_obstacle(level(p));
    ASSERT_TRUE(r.found);
    // Distance: edge at x = c - sqrt(2)/2 = 0.59289, minus the base's extent along x.
    EXPECT_DISTANCE(r.distance, c - h - k.e);
    // Obstacle witness on the edge: x = c - sqrt(2)/2, y = 0, z within the base's face.
    const Eigen::Vector3d s = r.point_other_W - p;
    EXPECT_NEAR(s.x(), c - h, kGjkSlack);
    EXPECT_NEAR(s.y(), 0.0, kGjkPoint);
    EXPECT_LE(std::abs(s.z()), k.zmax + kGjkPoint);
    EXPECT_NEAR(r.point_robot_W.x() - p.x(), k.e, kGjkSlack);
    // Penetrating by 0.03 (the yawed cube's edge cuts into the base): centre the cube at
    // x = sqrt(2)/2 + e - 0.03, its edge at e - 0.03. The depth is 0.03 for the sphere and
    // capsule bases (ball-swept cores: r - dist(core, cube)) and for the box and cylinder too:
    // the edge's flanks are at 45 degrees to x and the cube is large, so every other way out
    // (along a flank normal, or sideways past the base) is longer than the 0.03 back along x.
    CollisionChecker deep(make_scene(
        base_shapes()[k.base].yaml,
        list({obstacle("type: box, size: [1, 1, 1]", p + Eigen::Vector3d(h + k.e - 0.03, 0, 0), {0, 0, kPi / 4})})));
    EXPECT_NEAR(deep.closest_obstacle(level(p)).distance, -0.03, kDepth);
    EXPECT_TRUE(deep.in_collision(level(p)));
  }
}

// A capsule obstacle (r 0.15, length 0.5) pitched by an angle: its axis is Ry(pitch) z =
// (sin pitch, 0, cos pitch). Against the sphere base (r 0.5 at the base origin) the distance is
// |nearest axis point| - 0.65.
TEST(CollisionPairs, PitchedCapsuleObstacleSideAndCap) {
  const Eigen::Vector3d p(1.0, 2.0, 3.0);
  const std::string capsule = "type: capsule, radius: 0.15, length: 0.5";
  {
    // Pitch pi/4, centre at (-0.5, 0, 0.5) from the base: the centre offset is perpendicular to
    // the axis ((-0.5, 0, 0.5) . (1, 0, 1)/sqrt2 = 0), so the nearest axis point is the centre,
    // sqrt(0.5) = 0.70711 away: distance 0.70711 - 0.65 = 0.05711, on the capsule's side.
    const Eigen::Vector3d c(-0.5, 0, 0.5);
    CollisionChecker checker(make_scene(base_shapes()[0].yaml, list({obstacle(capsule, p + c, {0, kPi / 4, 0})})));
    const ClosestPair r = checker.closest_obstacle(level(p));
    EXPECT_DISTANCE(r.distance, std::sqrt(0.5) - 0.65);
    const Eigen::Vector3d u = c.normalized();
    expect_point(r.point_robot_W, p + 0.5 * u, kGjkPoint, "robot point (sphere surface toward the centre)");
    expect_point(r.point_other_W, p + (c.norm() - 0.15) * u, kGjkPoint, "capsule side point");
  }
  {
    // Pitch 0.3, centre straight above at (0, 0, 1): the foot of the perpendicular from the base
    // origin lies at t = -c . u = -cos 0.3 = -0.955 on the axis, beyond the lower cap centre
    // (t = -0.25), so the nearest axis point is that cap centre a = c - 0.25 u and the distance
    // is |a| - 0.65, with the obstacle witness on the lower cap.
    const Eigen::Vector3d c(0, 0, 1), u(std::sin(0.3), 0, std::cos(0.3));
    const Eigen::Vector3d a = c - 0.25 * u;
    CollisionChecker checker(make_scene(base_shapes()[0].yaml, list({obstacle(capsule, p + c, {0, 0.3, 0})})));
    const ClosestPair r = checker.closest_obstacle(level(p));
    EXPECT_DISTANCE(r.distance, a.norm() - 0.65);
    expect_point(r.point_robot_W, p + 0.5 * a.normalized(), kGjkPoint, "robot point");
    expect_point(r.point_other_W, p + (a.norm() - 0.15) * a.normalized(), kGjkPoint, "capsule cap point");
    // The same capsule against the box base (0.6 x 0.4 x 0.2, top face z = 0.1): the lowest
    // capsule point is the bottom of the lower cap, at a.z - 0.15 = 1 - 0.25 cos 0.3 - 0.15,
    // and a.x = -0.25 sin 0.3 = -0.0739 lies over the top face: distance a.z - 0.15 - 0.1.
    CollisionChecker box(make_scene(base_shapes()[1].yaml, list({obstacle(capsule, p + c, {0, 0.3, 0})})));
    const ClosestPair rb = box.closest_obstacle(level(p));
    EXPECT_DISTANCE(rb.distance, a.z() - 0.25);
    expect_point(rb.point_other_W, p + Eigen::Vector3d(a.x(), 0, a.z() - 0.15), kGjkPoint, "cap bottom");
    EXPECT_NEAR(rb.point_robot_W.z() - p.z(), 0.1, kGjkSlack);
  }
}

// rpy order R = Rz(yaw) Ry(pitch) Rx(roll): rpy (pi/2, 0, pi/2) turns a capsule's axis z first to
// Rx(pi/2) z = (0, -1, 0), then Rz(pi/2) (0, -1, 0) = (1, 0, 0): it lies along x. (The other
// order would leave it along y.) Capsule r 0.15, length 0.5 with its centre at (1, 0, 0) from a
// sphere base of r 0.5: its near cap centre is at x = 0.75, distance 0.75 - 0.15 - 0.5 = 0.1.
// Along y it would be sqrt(1) - 0.65 = 0.35.
TEST(CollisionPairs, RollThenYawLaysACapsuleAlongX) {
  const Eigen::Vector3d p(0, 0, 1);
  CollisionChecker checker(
      make_scene(base_shapes()[0].yaml, list({obstacle("type: capsule, radius: 0.15, length: 0.5",
                                                       p + Eigen::Vector3d(1, 0, 0), {kPi / 2, 0, kPi / 2})})));
  const ClosestPair r = checker.closest_obstacle(level(p));
  EXPECT_DISTANCE(r.distance, 0.1);
  expect_point(r.point_other_W, p + Eigen::Vector3d(0.6, 0, 0), kGjkPoint, "cap tip");
  // A cylinder (r 0.2, length 0.6) rolled by pi/2 lies along y, 1 m above a box base whose top
  // is at z = 0.1: its lowest line is at z = 1 - 0.2, distance 0.7; rolled by 0 (upright) its
  // bottom face would be at 1 - 0.3.
  CollisionChecker cyl(make_scene(
      base_shapes()[1].yaml,
      list({obstacle("type: cylinder, radius: 0.2, length: 0.6", p + Eigen::Vector3d(0, 0, 1), {kPi / 2, 0, 0})})));
  const ClosestPair rc = cyl.closest_obstacle(level(p));
  EXPECT_DISTANCE(rc.distance, 0.7);
  EXPECT_NEAR(rc.point_other_W.z() - p.z(), 0.8, kGjkSlack);
  EXPECT_NEAR(rc.point_other_W.x() - p.x(), 0.0, kGjkPoint);  // the lowest line is x = 0
  EXPECT_LE(std::abs(rc.point_other_W.y() - p.y()), 0.2 + kGjkPoint);
}

// ---------------------------------------------------------------------------------------------
// 2. Link capsules against each obstacle type.
//
// The arm scene: a sphere base (r 0.1) and a 2-link arm mounted at m = p + (0, 0, -0.2) with the
// identity rotation, so the joints turn about z_B and the arm lies in the horizontal plane
// z = m.z: link 1 (a = 0.5, r 0.05) points along u1 = (cos q1, sin q1, 0), link 2 (a = 0.4,
// r 0.04) along u2 = (cos(q1 + q2), sin(q1 + q2), 0).
// ---------------------------------------------------------------------------------------------

const std::vector<Link> kArm2 = {{0.5, 0.0, 0.0, 0.05}, {0.4, 0.0, 0.0, 0.04}};
const Eigen::Vector3d kMount(0, 0, -0.2);
const std::string kSmallSphereBase = "{type: sphere, radius: 0.1}";

Scene arm2_scene(const std::vector<std::string>& obstacles) {
  return make_scene(kSmallSphereBase, list(obstacles), kArm2, kMount);
}

TEST(CollisionPairs, ArmCapsulesInTheHorizontalPlane) {
  CollisionChecker checker(arm2_scene({}));
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const double q1 = kPi / 6, q2 = -kPi / 3;
  const std::vector<LinkCapsule> c = link_capsules(checker.model(), level(p, 0.0, joints({q1, q2})));
  ASSERT_EQ(c.size(), 2u);
  const Eigen::Vector3d u1(std::cos(q1), std::sin(q1), 0), u2(std::cos(q1 + q2), std::sin(q1 + q2), 0);
  expect_point(c[0].a_W, m, 1e-12, "link 1 start");
  expect_point(c[0].b_W, m + 0.5 * u1, 1e-12, "link 1 end");
  expect_point(c[1].a_W, m + 0.5 * u1, 1e-12, "link 2 start");
  expect_point(c[1].b_W, m + 0.5 * u1 + 0.4 * u2, 1e-12, "link 2 end");
  EXPECT_EQ(c[0].radius, 0.05);
  EXPECT_EQ(c[1].radius, 0.04);
}

// q = 0: both links along +x at z = m.z. A floor box whose top face is 0.3 below the arm: link 1
// (r 0.05) is 0.25 from it, link 2 (r 0.04) 0.26, the base sphere 0.5 - 0.1 = 0.4.
TEST(CollisionPairs, LinkSideAgainstBoxFace) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  for (double top : {-0.3, -0.05 - kTouch, -0.04}) {
    SCOPED_TRACE("box top " + num(top) + " from the arm");
    CollisionChecker checker(
        arm2_scene({obstacle("type: box, size: [3, 3, 1]", m + Eigen::Vector3d(0.45, 0, top - 0.5))}));
    const ClosestPair r = checker.closest_obstacle(level(p, 0.0, joints({0, 0})));
    // Link 1's lowest line is z = m.z - 0.05: distance -top - 0.05 (0.25, 1e-4 and -0.01, a
    // penetration of the capsule's side into the face: depth r - dist(axis, face) = 0.01).
    const double expected = -top - 0.05;
    EXPECT_EQ(r.robot_part, 1);
    EXPECT_DISTANCE(r.distance, expected);
    EXPECT_NEAR(r.point_robot_W.z(), m.z() - 0.05, kGjkSlack);
    EXPECT_NEAR(r.point_other_W.z(), m.z() + top, kGjkSlack);
    EXPECT_NEAR(r.point_robot_W.y(), m.y(), expected < 0 ? kTangentPen : kGjkPoint);
    EXPECT_GE(r.point_robot_W.x(), m.x() - kTangentPen);
    EXPECT_LE(r.point_robot_W.x(), m.x() + 0.5 + kTangentPen);
    EXPECT_EQ(checker.in_collision(level(p, 0.0, joints({0, 0}))), expected < 0);
  }
}

// q = (pi/6, -pi/3): link 2 points along u2 = (cos 30, -sin 30, 0) from the end of link 1, and
// its end (frame 2's origin) is at m + 0.5 u1 + 0.4 u2 = m + (0.9 cos 30, 0.05, 0). A box face
// normal to x at x = tip.x + 0.04 + g meets link 2's end cap: the capsule's extreme point along
// +x is tip + 0.04 x (on the cap, since (0.04 x) . u2 > 0), distance g.
TEST(CollisionPairs, RotatedLinkCapAgainstBoxFace) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const Eigen::Vector3d tip = m + Eigen::Vector3d(0.9 * std::cos(kPi / 6), 0.05, 0);
  const RobotConfiguration x = level(p, 0.0, joints({kPi / 6, -kPi / 3}));
  for (double g : {0.03, kTouch, -0.01}) {
    SCOPED_TRACE("gap " + num(g));
    CollisionChecker checker(
        arm2_scene({obstacle("type: box, size: [1, 2, 2]", tip + Eigen::Vector3d(0.04 + g + 0.5, 0, 0))}));
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_EQ(r.robot_part, 2);
    EXPECT_DISTANCE(r.distance, g);
    expect_point(r.point_robot_W, tip + Eigen::Vector3d(0.04, 0, 0), g < 0 ? kTangentPen : kGjkPoint, "cap point");
    EXPECT_NEAR(r.point_other_W.x(), tip.x() + 0.04 + g, kGjkSlack);
    EXPECT_EQ(checker.in_collision(x), g < 0);
  }
}

// q = (pi/6, 0): link 2 runs along u1 from m + 0.5 u1 to m + 0.9 u1. A sphere (r 0.1) centred at
// m + 0.7 u1 + (0.04 + g + 0.1) n, n = (-sin 30, cos 30, 0) the in-plane normal, faces link 2's
// side at its middle: distance g. (Link 1's end, 0.2 back along the axis, is
// sqrt(0.2^2 + 0.19^2) - 0.15 = 0.126 from it at g = 0.05; the base further.)
TEST(CollisionPairs, RotatedLinkSideAgainstSphere) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const Eigen::Vector3d u1(std::cos(kPi / 6), std::sin(kPi / 6), 0), n(-std::sin(kPi / 6), std::cos(kPi / 6), 0);
  const RobotConfiguration x = level(p, 0.0, joints({kPi / 6, 0}));
  for (double g : {0.05, kTouch, -0.02}) {
    SCOPED_TRACE("gap " + num(g));
    const Eigen::Vector3d c = m + 0.7 * u1 + (0.04 + g + 0.1) * n;
    CollisionChecker checker(arm2_scene({obstacle("type: sphere, radius: 0.1", c)}));
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_EQ(r.robot_part, 2);
    EXPECT_DISTANCE(r.distance, g);
    const double tol = g < 0 ? kTangentPen : kGjkPoint;
    expect_point(r.point_robot_W, m + 0.7 * u1 + 0.04 * n, tol, "link 2 side point");
    expect_point(r.point_other_W, m + 0.7 * u1 + (0.04 + g) * n, tol, "sphere point");
    EXPECT_EQ(checker.in_collision(x), g < 0);
  }
}

// q = 0, a sphere (r 0.1) straight ahead of link 2's end cap: centre at m + (0.94 + g + 0.1) x.
TEST(CollisionPairs, LinkEndCapAgainstSphere) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const RobotConfiguration x = level(p, 0.0, joints({0, 0}));
  for (double g : {0.05, kTouch, -0.02}) {
    SCOPED_TRACE("gap " + num(g));
    CollisionChecker checker(
        arm2_scene({obstacle("type: sphere, radius: 0.1", m + Eigen::Vector3d(0.94 + g + 0.1, 0, 0))}));
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_EQ(r.robot_part, 2);
    EXPECT_DISTANCE(r.distance, g);
    expect_point(r.point_robot_W, m + Eigen::Vector3d(0.94, 0, 0), g < 0 ? kTangentPen : kGjkPoint, "cap tip");
    expect_point(r.point_other_W, m + Eigen::Vector3d(0.94 + g, 0, 0), g < 0 ? kTangentPen : kGjkPoint, "sphere");
  }
}

// q = 0, an upright cylinder (r 0.1, length 1) beside link 2's middle: axis at
// m + (0.7, 0.04 + g + 0.1, .): the link's axis and the cylinder's axis cross at right angles
// 0.14 + g apart, distance g, unique witnesses m + (0.7, 0.04, 0) and m + (0.7, 0.04 + g, 0).
// (Link 1's end is sqrt(0.2^2 + 0.19^2) - 0.15 = 0.126 from the cylinder at g = 0.05.) Depth
// when penetrating: r - dist(link axis, cylinder) = |g|.
TEST(CollisionPairs, LinkSideAgainstUprightCylinder) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const RobotConfiguration x = level(p, 0.0, joints({0, 0}));
  for (double g : {0.05, kTouch, -0.01}) {
    SCOPED_TRACE("gap " + num(g));
    CollisionChecker checker(
        arm2_scene({obstacle("type: cylinder, radius: 0.1, length: 1", m + Eigen::Vector3d(0.7, 0.14 + g, 0))}));
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_EQ(r.robot_part, 2);
    EXPECT_DISTANCE(r.distance, g);
    const double tol = g < 0 ? kTangentPen : kGjkPoint;
    expect_point(r.point_robot_W, m + Eigen::Vector3d(0.7, 0.04, 0), tol, "link 2 side");
    expect_point(r.point_other_W, m + Eigen::Vector3d(0.7, 0.04 + g, 0), tol, "cylinder side");
    EXPECT_EQ(checker.in_collision(x), g < 0);
  }
}

// q = 0. A capsule obstacle (r 0.06, length 0.6) with rpy (0, pi/2, pi/2): axis Rz(pi/2) Ry(pi/2) z
// = Rz(pi/2) x = y, so it crosses over link 1 at right angles. Centre m + (0.25, 0, 0.11 + g): its
// axis is 0.11 + g above link 1's, distance g; witnesses m + (0.25, 0, 0.05) and + (0, 0, g).
// (The base sphere, centre m + (0, 0, 0.2), is |(0.25, 0, -0.09 + g)| - 0.16 = 0.097 away at
// g = 0.03.)
TEST(CollisionPairs, LinkSideAgainstCrossingCapsule) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const RobotConfiguration x = level(p, 0.0, joints({0, 0}));
  for (double g : {0.03, kTouch, -0.01}) {
    SCOPED_TRACE("gap " + num(g));
    CollisionChecker checker(arm2_scene({obstacle("type: capsule, radius: 0.06, length: 0.6",
                                                  m + Eigen::Vector3d(0.25, 0, 0.11 + g), {0, kPi / 2, kPi / 2})}));
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_EQ(r.robot_part, 1);
    EXPECT_DISTANCE(r.distance, g);
    const double tol = g < 0 ? kTangentPen : kGjkPoint;
    expect_point(r.point_robot_W, m + Eigen::Vector3d(0.25, 0, 0.05), tol, "link 1 top");
    expect_point(r.point_other_W, m + Eigen::Vector3d(0.25, 0, 0.05 + g), tol, "capsule bottom");
    EXPECT_EQ(checker.in_collision(x), g < 0);
  }
}

// q = 0. A capsule obstacle (r 0.06, length 0.6) with rpy (pi/2, 0, pi/2) lies along x (see
// RollThenYawLaysACapsuleAlongX), centred beyond link 2's end at m + (0.94 + g + 0.06 + 0.3) x:
// cap to cap on the common axis, distance g.
TEST(CollisionPairs, LinkEndCapAgainstCapsuleCap) {
  const Eigen::Vector3d p(1, 0.5, 2), m = p + kMount;
  const RobotConfiguration x = level(p, 0.0, joints({0, 0}));
  for (double g : {0.03, kTouch, -0.01}) {
    SCOPED_TRACE("gap " + num(g));
    CollisionChecker checker(arm2_scene({obstacle("type: capsule, radius: 0.06, length: 0.6",
                                                  m + Eigen::Vector3d(0.94 + g + 0.36, 0, 0), {kPi / 2, 0, kPi / 2})}));
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_EQ(r.robot_part, 2);
    EXPECT_DISTANCE(r.distance, g);
    const double tol = g < 0 ? kTangentPen : kGjkPoint;
    expect_point(r.point_robot_W, m + Eigen::Vector3d(0.94, 0, 0), tol, "link 2 tip");
    expect_point(r.point_other_W, m + Eigen::Vector3d(0.94 + g, 0, 0), tol, "capsule tip");
  }
}

// A link hanging straight down (the capsule axis is -z, where the rotation taking z to the axis
// is a half turn) and one pointing straight up. Mount rpy (pi/2, 0, 0): z_0 = Rx(pi/2) z =
// (0, -1, 0), x_0 = x, y_0 = z, so link 1 points along x_0 cos q + y_0 sin q = (cos q, 0, sin q):
// q = -pi/2 is straight down, +pi/2 straight up. One link, a = 0.5, r 0.05, mounted 0.2 below.
TEST(CollisionPairs, VerticalLinkAgainstFloorAndCeiling) {
  const Eigen::Vector3d p(0.2, -0.3, 2), m = p + kMount;
  const Scene scene = make_scene(
      kSmallSphereBase,
      list({obstacle("type: box, size: [2, 2, 1]", Eigen::Vector3d(p.x(), p.y(), m.z() - 0.55 - 0.07 - 0.5)),
            obstacle("type: box, size: [2, 2, 1]", Eigen::Vector3d(p.x(), p.y(), m.z() + 0.55 + 0.04 + 0.5))}),
      {{0.5, 0.0, 0.0, 0.05}}, kMount, {kPi / 2, 0, 0});
  CollisionChecker checker(scene);
  // Down: the link's bottom is at m.z - 0.55, the floor's top 0.07 lower (the ceiling is
  // 0.55 + 0.04 + 0.55 = 1.14 above the bottom).
  const RobotConfiguration down = level(p, 0.0, joints({-kPi / 2}));
  const std::vector<LinkCapsule> cd = link_capsules(checker.model(), down);
  expect_point(cd[0].b_W, m - Eigen::Vector3d(0, 0, 0.5), 1e-12, "link end, hanging");
  const ClosestPair rd = checker.closest_obstacle(down);
  EXPECT_EQ(rd.robot_part, 1);
  EXPECT_EQ(rd.obstacle, 0);
  EXPECT_DISTANCE(rd.distance, 0.07);
  expect_point(rd.point_robot_W, m - Eigen::Vector3d(0, 0, 0.55), kGjkPoint, "bottom of the hanging link");
  // Up: the top of the link is at m.z + 0.55, the ceiling 0.04 above; the base sphere's top
  // (m.z + 0.3) is further.
  const ClosestPair ru = checker.closest_obstacle(level(p, 0.0, joints({kPi / 2})));
  EXPECT_EQ(ru.robot_part, 1);
  EXPECT_EQ(ru.obstacle, 1);
  EXPECT_DISTANCE(ru.distance, 0.04);
  expect_point(ru.point_robot_W, m + Eigen::Vector3d(0, 0, 0.55), kGjkPoint, "top of the raised link");
}

// A zero-length link (DH a = d = 0): link 2's capsule degenerates to a ball of r 0.08 at frame
// 1's origin, the end of link 1 (a = 0.5, r 0.03). q1 = pi/4: tip = m + 0.5 (cos 45, sin 45, 0).
// The ball (r 0.08) contains link 1's end cap (r 0.03), so it is nearest to what lies beyond it.
TEST(CollisionPairs, ZeroLengthLinkIsABallAtTheFrameOrigin) {
  const std::vector<Link> arm = {{0.5, 0.0, 0.0, 0.03}, {0.0, 0.0, 0.0, 0.08}};
  const Eigen::Vector3d p(-1, 1, 1.5), m = p + kMount;
  const Eigen::Vector3d u1(std::cos(kPi / 4), std::sin(kPi / 4), 0);
  const Eigen::Vector3d tip = m + 0.5 * u1;
  const RobotConfiguration x = level(p, 0.0, joints({kPi / 4, 1.0}));  // q2 turns the ball only
  {
    CollisionChecker checker(make_scene(kSmallSphereBase, "[]", arm, kMount));
    const std::vector<LinkCapsule> c = link_capsules(checker.model(), x);
    expect_point(c[1].a_W, tip, 1e-12, "ball centre (a)");
    expect_point(c[1].b_W, tip, 1e-12, "ball centre (b)");
    EXPECT_EQ(c[1].radius, 0.08);
  }
  const Eigen::Vector3d w(std::sin(kPi / 4), 0, std::cos(kPi / 4));    // pitched capsule axis
  const Eigen::Vector3d nw(std::cos(kPi / 4), 0, -std::sin(kPi / 4));  // normal to it, in x-z
  ASSERT_NEAR(w.dot(nw), 0.0, 1e-15);
  struct Case {
    const char* name;
    std::string shape;
    Eigen::Vector3d centre_from_tip, rpy, dir;  // dir: from the ball centre to the obstacle
    double reach;                               // obstacle centre to its surface along -dir
  };
  const Eigen::Vector3d up(0, 0, 1);
  for (double g : {0.04, kTouch, -0.02}) {
    const std::vector<Case> cases = {
        // a sphere (r 0.1) straight above the ball: link 1's top (r 0.03) is 0.05 further.
        {"sphere", "type: sphere, radius: 0.1", (0.08 + g + 0.1) * up, Eigen::Vector3d::Zero(), up, 0.1},
        // a box above the ball, bottom face at tip.z + 0.08 + g.
        {"box", "type: box, size: [0.4, 0.4, 0.4]", (0.08 + g + 0.2) * up, Eigen::Vector3d::Zero(), up, 0.2},
        // an upright cylinder (r 0.1) ahead of the ball along u1.
        {"cylinder", "type: cylinder, radius: 0.1, length: 0.6", (0.08 + g + 0.1) * u1, Eigen::Vector3d::Zero(), u1,
         0.1},
        // a capsule (r 0.1, length 0.4) pitched by pi/4 (axis w), centred on the normal nw
        // through the ball's centre: the nearest axis point is its centre.
        {"capsule", "type: capsule, radius: 0.1, length: 0.4", (0.08 + g + 0.1) * nw, Eigen::Vector3d(0, kPi / 4, 0),
         nw, 0.1},
    };
    for (const Case& k : cases) {
      SCOPED_TRACE(std::string(k.name) + ", gap " + num(g));
      CollisionChecker checker(
          make_scene(kSmallSphereBase, list({obstacle(k.shape, tip + k.centre_from_tip, k.rpy)}), arm, kMount));
      const ClosestPair r = checker.closest_obstacle(x);
      EXPECT_EQ(r.robot_part, 2);
      // Ball of r 0.08 and the obstacle g apart along dir (depth |g| for a ball).
      EXPECT_DISTANCE(r.distance, g);
      const double tol = g < 0 ? kTangentPen : kGjkPoint;
      expect_point(r.point_robot_W, tip + 0.08 * k.dir, tol, "ball surface");
      expect_point(r.point_other_W, tip + (0.08 + g) * k.dir, tol, "obstacle surface");
      EXPECT_EQ(checker.in_collision(x), g < 0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 3. The base's pose.
// ---------------------------------------------------------------------------------------------

// Rigid motions of the whole scene leave distances unchanged: with the robot at (p, yaw) and the
// obstacles carried along by the same motion (positions p + Rz(yaw) o, box yaw increased by yaw),
// every distance equals that at (0, yaw 0), and the witness points move with the motion.
TEST(CollisionPairs, TranslatingAndYawingTheBaseCarriesTheDistances) {
  const Eigen::VectorXd q = joints({0.4, -0.9});
  const std::vector<Eigen::Vector3d> offsets = {{0.6, 0.4, -0.25}, {-0.3, -0.2, 0.4}, {0.95, -0.3, -0.1}};
  struct Motion {
    Eigen::Vector3d p;
    double yaw;
  };
  auto scene_at = [&](const Motion& mo) {
    const Eigen::Matrix3d R = rotation_from_rpy({0, 0, mo.yaw});
    return arm2_scene({obstacle("type: sphere, radius: 0.1", mo.p + R * offsets[0]),
                       obstacle("type: box, size: [0.3, 0.2, 0.1]", mo.p + R * offsets[1], {0, 0, 0.3 + mo.yaw}),
                       obstacle("type: capsule, radius: 0.05, length: 0.3", mo.p + R * offsets[2], {0.5, 0, mo.yaw})});
  };
  const Motion ref{Eigen::Vector3d::Zero(), 0.0};
  CollisionChecker r0(scene_at(ref));
  const ClosestPair c0 = r0.closest_obstacle(level(ref.p, ref.yaw, q));
  ASSERT_TRUE(c0.found);
  for (const Motion& mo : {Motion{{1.5, -2, 3}, 0.0}, Motion{{0, 0, 0}, kPi / 2}, Motion{{-2, 1, 0.5}, 2.3}}) {
    SCOPED_TRACE("p = " + vec(mo.p) + ", yaw " + num(mo.yaw));
    CollisionChecker checker(scene_at(mo));
    const ClosestPair c = checker.closest_obstacle(level(mo.p, mo.yaw, q));
    EXPECT_EQ(c.robot_part, c0.robot_part);
    EXPECT_EQ(c.obstacle, c0.obstacle);
    EXPECT_NEAR(c.distance, c0.distance, kGjkSlack);
    const Eigen::Matrix3d R = rotation_from_rpy({0, 0, mo.yaw});
    expect_point(c.point_robot_W, mo.p + R * c0.point_robot_W, kGjkPoint, "robot witness carried");
    expect_point(c.point_other_W, mo.p + R * c0.point_other_W, kGjkPoint, "obstacle witness carried");
  }
}

// Moving the robot alone: a sphere base (r 0.5) and a sphere obstacle (r 0.25) 1 m ahead along
// x: distance 0.25; the base moved by (dx, dy, dz) gives |(1 - dx, -dy, -dz)| - 0.75.
TEST(CollisionPairs, TranslatingTheBaseAlone) {
  const Eigen::Vector3d o(2, 3, 1);
  CollisionChecker checker(make_scene(base_shapes()[0].yaml, list({obstacle("type: sphere, radius: 0.25", o)})));
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0),
                                   Eigen::Vector3d(-0.2, 0.3, 0.1), Eigen::Vector3d(0.3, 0, 0)}) {
    const Eigen::Vector3d p = o - Eigen::Vector3d(1, 0, 0) + d;
    SCOPED_TRACE("moved by " + vec(d));
    EXPECT_DISTANCE(checker.closest_obstacle(level(p)).distance, (o - p).norm() - 0.75);
  }
}

// Yawing the robot alone. The box base (0.6 x 0.4 x 0.2) yawed by 45 degrees reaches
// x = 0.3 cos 45 + 0.2 sin 45 = 0.5 / sqrt 2 = 0.35355 with its vertical edge at local
// (0.3, -0.2), i.e. world (0.35355, 0.07071); yawed by 90 degrees it reaches x = 0.2. A box
// obstacle with its -x face at x = 0.5 is 0.2, 0.14645 and 0.3 away.
TEST(CollisionPairs, YawingABoxBase) {
  const Eigen::Vector3d p(0.1, 0.2, 1.0);
  CollisionChecker checker(make_scene(base_shapes()[1].yaml,
                                      list({obstacle("type: box, size: [1, 2, 2]", p + Eigen::Vector3d(1.0, 0, 0))})));
  EXPECT_NEAR(checker.closest_obstacle(level(p, 0.0)).distance, 0.2, kSeparated);
  const ClosestPair r45 = checker.closest_obstacle(level(p, kPi / 4));
  EXPECT_NEAR(r45.distance, 0.5 - 0.5 / std::sqrt(2.0), kSeparated);
  EXPECT_NEAR(r45.point_robot_W.x() - p.x(), 0.5 / std::sqrt(2.0), kNormal);
  EXPECT_NEAR(r45.point_robot_W.y() - p.y(), 0.1 / std::sqrt(2.0), kNormal);  // 0.3 sin 45 - 0.2 cos 45
  EXPECT_LE(std::abs(r45.point_robot_W.z() - p.z()), 0.1 + kNormal);
  EXPECT_NEAR(checker.closest_obstacle(level(p, kPi / 2)).distance, 0.3, kSeparated);
  EXPECT_NEAR(checker.closest_obstacle(level(p, -kPi / 2)).distance, 0.3, kSeparated);
}

// Yawing carries the arm: at yaw pi/2 the straight arm (q = 0) points along +y, and a sphere
// (r 0.1) at m + (0, 0.94 + 0.05 + 0.1, 0) is 0.05 from link 2's end cap. At yaw 0 the same
// sphere is nearest the base sphere: |(0, 1.09, -0.2)| - 0.2.
TEST(CollisionPairs, YawingTheBaseSwingsTheArm) {
  const Eigen::Vector3d p(0.3, -0.2, 1.5), m = p + kMount;
  CollisionChecker checker(arm2_scene({obstacle("type: sphere, radius: 0.1", m + Eigen::Vector3d(0, 1.09, 0))}));
  const ClosestPair r = checker.closest_obstacle(level(p, kPi / 2, joints({0, 0})));
  EXPECT_EQ(r.robot_part, 2);
  EXPECT_DISTANCE(r.distance, 0.05);
  expect_point(r.point_robot_W, m + Eigen::Vector3d(0, 0.94, 0), kGjkPoint, "cap tip along +y");
  const ClosestPair r0 = checker.closest_obstacle(level(p, 0.0, joints({0, 0})));
  EXPECT_EQ(r0.robot_part, 0);
  EXPECT_DISTANCE(r0.distance, std::hypot(1.09, 0.2) - 0.2);
}

// A tilted base. The box base (0.6 x 0.4 x 0.2: half-width 0.3 along x_B, half-height 0.1) at
// height 0.5 over a floor box whose top face is z = 0. Level: the bottom face is 0.4 above the
// floor. Pitched by theta (R_WB = Ry(theta), which takes x_B to (cos, 0, -sin)), its lowest points
// are the bottom edge at local (0.3, y, -0.1), at z = 0.5 - 0.3 sin theta - 0.1 cos theta and
// x = 0.3 cos theta - 0.1 sin theta: the distance drops by 0.3 sin theta (half-width * sin tilt)
// plus 0.1 (cos theta - 1) for the half-height. Rolled by phi (Rx(phi), y_B -> (0, cos, sin)),
// the edge at (x, -0.2, -0.1) goes lowest: z = 0.5 - 0.2 sin phi - 0.1 cos phi. A yaw on top of
// the pitch changes nothing vertical.
TEST(CollisionPairs, TiltedWideBaseOverAFloor) {
  const Eigen::Vector3d p(0.3, -0.4, 0.5);
  CollisionChecker checker(
      make_scene(base_shapes()[1].yaml, list({obstacle("type: box, size: [4, 4, 1]", Eigen::Vector3d(0, 0, -0.5))})));
  auto at = [&](const Eigen::Vector3d& rpy) {
    RobotConfiguration x;
    x.p_WB = p;
    x.R_WB = rotation_from_rpy(rpy);
    x.q = Eigen::VectorXd();
    return checker.closest_obstacle(x);
  };
  EXPECT_NEAR(at({0, 0, 0}).distance, 0.4, kSeparated);
  for (double theta : {0.1, 0.3, -0.3, 0.5}) {
    SCOPED_TRACE("pitch " + num(theta));
    const ClosestPair r = at({0, theta, 0});
    const double s = std::abs(std::sin(theta)), c = std::cos(theta);
    EXPECT_NEAR(r.distance, 0.5 - 0.3 * s - 0.1 * c, kSeparated);
    EXPECT_NEAR(0.4 - r.distance, 0.3 * s + 0.1 * (c - 1), kSeparated);
    EXPECT_NEAR(r.point_robot_W.z(), 0.5 - 0.3 * s - 0.1 * c, kNormal);
    // The lowest edge is the +x one for theta > 0, the -x one for theta < 0.
    EXPECT_NEAR(std::abs(r.point_robot_W.x() - p.x()), 0.3 * c - 0.1 * s, kNormal);
    EXPECT_NEAR(r.point_other_W.z(), 0.0, kNormal);
    EXPECT_NEAR(at({0, theta, 1.1}).distance, 0.5 - 0.3 * s - 0.1 * c, kSeparated);  // + yaw
  }
  for (double phi : {0.2, -0.4}) {
    SCOPED_TRACE("roll " + num(phi));
    const double s = std::abs(std::sin(phi)), c = std::cos(phi);
    EXPECT_NEAR(at({phi, 0, 0}).distance, 0.5 - 0.2 * s - 0.1 * c, kSeparated);
  }
  // Pitch 1.2: 0.5 - 0.3 sin 1.2 - 0.1 cos 1.2 = 0.5 - 0.27961 - 0.03624 = 0.18415; at height
  // 0.25 the edge dips 0.06585 into the floor (box edge into a face: by the separating axes the
  // floor's normal is the shortest way out, so the depth is exact).
  EXPECT_NEAR(at({0, 1.2, 0}).distance, 0.5 - 0.3 * std::sin(1.2) - 0.1 * std::cos(1.2), kSeparated);
  RobotConfiguration low;
  low.p_WB = Eigen::Vector3d(p.x(), p.y(), 0.25);
  low.R_WB = rotation_from_rpy({0, 1.2, 0});
  const ClosestPair rl = checker.closest_obstacle(low);
  EXPECT_NEAR(rl.distance, 0.25 - 0.3 * std::sin(1.2) - 0.1 * std::cos(1.2), kDepth);
  EXPECT_TRUE(checker.in_collision(low));
}

// A tilted base carries the arm's capsules: link_capsules(x).a_W = p + R_WB p_B0.
TEST(CollisionPairs, TiltedBaseCarriesTheArm) {
  CollisionChecker checker(arm2_scene({}));
  RobotConfiguration x;
  x.p_WB = Eigen::Vector3d(1, 2, 3);
  x.R_WB = rotation_from_rpy({0.2, -0.3, 0.7});
  x.q = joints({0.5, -1.0});
  const std::vector<LinkCapsule> c = link_capsules(checker.model(), x);
  const Eigen::Vector3d u1(std::cos(0.5), std::sin(0.5), 0), u2(std::cos(-0.5), std::sin(-0.5), 0);
  expect_point(c[0].a_W, x.p_WB + x.R_WB * kMount, 1e-12, "link 1 start");
  expect_point(c[1].b_W, x.p_WB + x.R_WB * (kMount + 0.5 * u1 + 0.4 * u2), 1e-12, "link 2 end");
}

// ---------------------------------------------------------------------------------------------
// 4. closest_obstacle among several; in_collision and clear_by against the signed distance.
// ---------------------------------------------------------------------------------------------

// Sphere base (r 0.5) at the origin; obstacles: 0 a unit cube 0.3 away along +x (centre 1.3),
// 1 a sphere r 0.25 0.2 away along +y (centre 0.95), 2 a cylinder r 0.2 0.15 away along -x
// (axis at x = -0.85), 3 a capsule r 0.15, length 0.5 0.25 away along +z (centre 1.15).
TEST(CollisionPairs, ClosestObstacleOfSeveral) {
  const Scene scene = make_scene(
      base_shapes()[0].yaml,
      list({obstacle("type: box, size: [1, 1, 1]", {1.3, 0, 0}), obstacle("type: sphere, radius: 0.25", {0, 0.95, 0}),
            obstacle("type: cylinder, radius: 0.2, length: 0.6", {-0.85, 0, 0}),
            obstacle("type: capsule, radius: 0.15, length: 0.5", {0, 0, 1.15})}));
  CollisionChecker checker(scene);
  EXPECT_EQ(checker.obstacle_count(), 4);
  struct Case {
    Eigen::Vector3d p;
    int obstacle;
    double distance;
  };
  const std::vector<Case> cases = {
      {{0, 0, 0}, 2, 0.15},  // the cylinder
      // 0.1 toward the sphere: 0.1 from it; the cylinder is hypot(0.85, 0.1) - 0.7 = 0.15586.
      {{0, 0.1, 0}, 1, 0.1},
      {{0.25, 0, 0}, 0, 0.05},   // 0.25 toward the cube
      {{0, 0, 0.2}, 3, 0.05},    // 0.2 up toward the capsule (its lower cap centre at z = 0.9)
      {{-0.2, 0, 0}, 2, -0.05},  // into the cylinder
  };
  for (const Case& k : cases) {
    SCOPED_TRACE("base at " + vec(k.p));
    const ClosestPair r = checker.closest_obstacle(level(k.p));
    ASSERT_TRUE(r.found);
    EXPECT_EQ(r.obstacle, k.obstacle);
    EXPECT_EQ(r.robot_part, 0);
    EXPECT_DISTANCE(r.distance, k.distance);
  }
}

// With the arm: link 2's end cap is nearest a box ahead of it, though a sphere sits above the
// base. p = (0, 0, 1), q = 0: link 2 ends at m + 0.94 x = (0.94, 0, 0.8); the box's -x face is at
// 1.0 (0.06 away); the sphere (r 0.1) centred 0.35 above the base origin is 0.15 from the base.
TEST(CollisionPairs, ClosestObstacleReportsTheLink) {
  CollisionChecker checker(arm2_scene(
      {obstacle("type: sphere, radius: 0.1", {0, 0, 1.35}), obstacle("type: box, size: [0.2, 1, 1]", {1.1, 0, 0.8})}));
  const ClosestPair r = checker.closest_obstacle(level({0, 0, 1}, 0.0, joints({0, 0})));
  EXPECT_EQ(r.robot_part, 2);
  EXPECT_EQ(r.obstacle, 1);
  EXPECT_DISTANCE(r.distance, 0.06);
  // Fold link 2 up out of the way (q2 = pi/2: it points along +y from x = 0.5, its cap at
  // (0.5, 0.44)): link 1's cap (x = 0.55) is 0.45 from the box; the sphere, 0.15, is nearest.
  const ClosestPair f = checker.closest_obstacle(level({0, 0, 1}, 0.0, joints({0, kPi / 2})));
  EXPECT_EQ(f.robot_part, 0);
  EXPECT_EQ(f.obstacle, 0);
  EXPECT_DISTANCE(f.distance, 0.15);
}

// Two obstacles penetrating the same part: the deeper one is the closest pair. The sphere base
// (r 0.5) at the origin; a sphere (r 0.25) 0.74 along +x (depth 0.01) and one 0.70 along -x
// (depth 0.05), listed in both orders.
// Once a bug, found by this test and fixed: closest_obstacle() misses the deeper penetration when the broad phase meets the shallower
// one first. It feeds the signed distance back to FCL's DynamicAABBTreeCollisionManager as the
// pruning bound (`dist = std::min(dist, pair.distance)`); once it is negative, every other
// obstacle whose AABB overlaps the part's (AABB distance 0, not < the negative bound) is pruned
// without being measured. The result depends on the obstacles' order in the scene: with the
// deep sphere listed first, closest_obstacle() returns -0.0099999870 and obstacle 1 (the shallow
// one) instead of -0.05 and obstacle 0 (listed second, it is right). in_collision() is unaffected.
TEST(CollisionPairs, DeepestOfTwoPenetratingObstaclesIsReported) {
  const std::string shallow = obstacle("type: sphere, radius: 0.25", {0.74, 0, 0});
  const std::string deep = obstacle("type: sphere, radius: 0.25", {-0.70, 0, 0});
  for (bool deep_first : {false, true}) {
    SCOPED_TRACE(deep_first ? "deep obstacle listed first" : "shallow obstacle listed first");
    CollisionChecker checker(
        make_scene(base_shapes()[0].yaml, deep_first ? list({deep, shallow}) : list({shallow, deep})));
    const ClosestPair r = checker.closest_obstacle(level({0, 0, 0}));
    EXPECT_NEAR(r.distance, -0.05, kDepth);
    EXPECT_EQ(r.obstacle, deep_first ? 0 : 1);
    EXPECT_TRUE(checker.in_collision(level({0, 0, 0})));
  }
}

// Once a bug, found by this test and fixed: separated distances are not exact, contrary to the header ("exact for the sphere, box,
// cylinder and capsule pairs used here"). The checker's DistanceRequest keeps FCL's default
// distance_tolerance (1e-6), and libccd's GJK stops as soon as an iteration improves the
// distance by less than that, which on curved shapes (spheres, capsules, cylinders, balls of
// zero-length links) leaves it above the true distance (measured with FCL 0.7.0):
//   a zero-length link's ball (r 0.08) 0.04 under a box face     0.0402525  (+2.5e-4 m),
//     its witness point 2.3e-3 m off the ball's top;
//   a hanging link's end cap 0.07 over a floor box               0.0700092  (+9.2e-6),
//     witness 5.6e-4 m off;
//   a level link's side 0.25 over a box face                     0.2500042  (+4.2e-6);
//   a sphere base 0.1 under a sphere obstacle (along z)          0.1000003  (+3.3e-7);
//   link 1 0.01 over the floor: reported 0.010002, so clear_by(x, 0.010001) is true although the
//     robot is only 0.01 from the floor (clearances are over-reported, the unsafe direction).
// Fix: set request.distance_tolerance (e.g. 1e-9) in signed_distance_request(); with 1e-9 the
// ball case above comes out within 2e-9 m (checked against FCL directly).
TEST(CollisionPairs, SeparatedDistancesAreExact) {
  const std::vector<Link> ball_arm = {{0.5, 0.0, 0.0, 0.03}, {0.0, 0.0, 0.0, 0.08}};
  const Eigen::Vector3d p(-1, 1, 1.5), m = p + kMount;
  const Eigen::Vector3d tip = m + 0.5 * Eigen::Vector3d(std::cos(kPi / 4), std::sin(kPi / 4), 0);
  {  // the ball 0.04 under a box face (ZeroLengthLinkIsABallAtTheFrameOrigin)
    CollisionChecker checker(make_scene(
        kSmallSphereBase, list({obstacle("type: box, size: [0.4, 0.4, 0.4]", tip + Eigen::Vector3d(0, 0, 0.32))}),
        ball_arm, kMount));
    const ClosestPair r = checker.closest_obstacle(level(p, 0.0, joints({kPi / 4, 1.0})));
    EXPECT_NEAR(r.distance, 0.04, kSeparated);
    expect_point(r.point_robot_W, tip + Eigen::Vector3d(0, 0, 0.08), 5 * kExactPoint, "ball top");
  }
  {  // the hanging link (VerticalLinkAgainstFloorAndCeiling)
    const Eigen::Vector3d q(0.2, -0.3, 2), mq = q + kMount;
    CollisionChecker checker(make_scene(
        kSmallSphereBase, list({obstacle("type: box, size: [2, 2, 1]", Eigen::Vector3d(q.x(), q.y(), mq.z() - 1.12))}),
        {{0.5, 0.0, 0.0, 0.05}}, kMount, {kPi / 2, 0, 0}));
    const ClosestPair r = checker.closest_obstacle(level(q, 0.0, joints({-kPi / 2})));
    EXPECT_NEAR(r.distance, 0.07, kSeparated);
    expect_point(r.point_robot_W, mq - Eigen::Vector3d(0, 0, 0.55), 5 * kExactPoint, "bottom of the link");
  }
  {  // link 1 level, 0.25 over a box face (LinkSideAgainstBoxFace)
    const Eigen::Vector3d q(1, 0.5, 2), mq = q + kMount;
    CollisionChecker checker(arm2_scene({obstacle("type: box, size: [3, 3, 1]", mq + Eigen::Vector3d(0.45, 0, -0.8))}));
    EXPECT_NEAR(checker.closest_obstacle(level(q, 0.0, joints({0, 0}))).distance, 0.25, kSeparated);
  }
  {  // sphere base (r 0.5) under a sphere obstacle (r 0.25), 0.1 apart along z (BasePair)
    CollisionChecker checker(
        make_scene(base_shapes()[0].yaml, list({obstacle("type: sphere, radius: 0.25", {0, 0, 0.85})})));
    EXPECT_NEAR(checker.closest_obstacle(level({0, 0, 0})).distance, 0.1, kSeparated);
  }
  {  // link 1 0.01 over the floor (InCollisionAndClearByAgreeWithTheDistance): clear by 0.01,
     // not by 0.01 + 1e-6
    CollisionChecker checker(arm2_scene({obstacle("type: box, size: [3, 3, 1]", {0, 0, -0.5})}));
    const RobotConfiguration x = level({0, 0, 0.26}, 0.0, joints({0, 0}));
    EXPECT_NEAR(checker.closest_obstacle(x).distance, 0.01, kSeparated);
    EXPECT_TRUE(checker.clear_by(x, 0.01 - kDepth));
    EXPECT_FALSE(checker.clear_by(x, 0.01 + kDepth));
  }
}

// clear_by's prefilter (each part's box grown by the clearance) must not drop an obstacle that
// is within the clearance diagonally: a sphere base (r 0.5) and a sphere (r 0.25) centred at
// (1, 1, 0): distance sqrt(2) - 0.75 = 0.66421, though each axis gap is 1 - 0.75 = 0.25. A unit
// cube yawed 45 degrees with its centre at (1.3, 0, 0) has its edge sqrt(2)/2 nearer: 0.09289.
TEST(CollisionPairs, ClearByLargeClearances) {
  {
    CollisionChecker checker(
        make_scene(base_shapes()[0].yaml, list({obstacle("type: sphere, radius: 0.25", {1, 1, 0})})));
    const RobotConfiguration x = level({0, 0, 0});
    const double d = std::sqrt(2.0) - 0.75;
    EXPECT_DISTANCE(checker.closest_obstacle(x).distance, d);
    EXPECT_TRUE(checker.clear_by(x, 0.3));  // more than every axis gap
    EXPECT_TRUE(checker.clear_by(x, d - kDepth));
    EXPECT_FALSE(checker.clear_by(x, d + kGjkSlack));
    EXPECT_FALSE(checker.clear_by(x, 5.0));
  }
  {
    CollisionChecker checker(make_scene(base_shapes()[0].yaml,
                                        list({obstacle("type: box, size: [1, 1, 1]", {1.3, 0, 0}, {0, 0, kPi / 4})})));
    const RobotConfiguration x = level({0, 0, 0});
    const double d = 1.3 - std::sqrt(0.5) - 0.5;
    EXPECT_DISTANCE(checker.closest_obstacle(x).distance, d);
    EXPECT_TRUE(checker.clear_by(x, d - kDepth));
    EXPECT_FALSE(checker.clear_by(x, d + kGjkSlack));
    // And on the far side of the box (past x = 1.3 + sqrt(2)/2) nothing.
    EXPECT_TRUE(checker.clear_by(level({3.5, 0, 0}), 3.5 - 1.3 - std::sqrt(0.5) - 0.5 - kDepth));
    EXPECT_FALSE(checker.clear_by(level({3.5, 0, 0}), 3.5 - 1.3 - std::sqrt(0.5) - 0.5 + kGjkSlack));
  }
}

TEST(CollisionPairs, NoObstaclesNothingFound) {
  for (bool arm : {false, true}) {
    SCOPED_TRACE(arm ? "k = 2" : "k = 0");
    const Scene scene = arm ? arm2_scene({}) : make_scene(base_shapes()[1].yaml, "[]");
    CollisionChecker checker(scene);
    EXPECT_EQ(checker.obstacle_count(), 0);
    const RobotConfiguration x = level({0, 0, 1}, 0.3, arm ? joints({0.2, 0.4}) : Eigen::VectorXd());
    const ClosestPair r = checker.closest_obstacle(x);
    EXPECT_FALSE(r.found);
    EXPECT_EQ(r.distance, std::numeric_limits<double>::infinity());
    EXPECT_FALSE(checker.in_collision(x));
    EXPECT_TRUE(checker.clear_by(x, 1e3));
  }
}

// in_collision is true iff the signed distance is negative; clear_by(x, d) is true iff the
// distance is >= d, checked 1e-7 above and below the distance, over separated, touching-close
// and penetrating configurations of the arm scene with four obstacles (self collision off, so
// only obstacles count).
TEST(CollisionPairs, InCollisionAndClearByAgreeWithTheDistance) {
  const Scene scene = arm2_scene(
      {obstacle("type: box, size: [3, 3, 1]", {0, 0, -0.5}), obstacle("type: sphere, radius: 0.2", {1.5, 0, 1.0}),
       obstacle("type: cylinder, radius: 0.1, length: 2", {0, 1.2, 1.0}),
       obstacle("type: capsule, radius: 0.1, length: 0.5", {-1.0, 0, 1.5}, {0, kPi / 2, 0})});
  CollisionChecker checker(scene, CollisionOptions{false, 0.0});
  struct Case {
    RobotConfiguration x;
    double expected;  // hand value
  };
  const std::vector<Case> cases = {
      // Hovering at z 1.2, q = 0: the arm (z 1.0) ends at x = 0.94, the sphere's near side is
      // at 1.3: 0.36; the floor is 1.0 - 0.05 = 0.95 below link 1: nearest is the sphere.
      {level({0, 0, 1.2}, 0.0, joints({0, 0})), 0.36},
      // At x = 0.36 - 1e-4 further: touching-close.
      {level({0.36 - kTouch, 0, 1.2}, 0.0, joints({0, 0})), kTouch},
      // At x = 0.38: 0.02 into the sphere (cap depth).
      {level({0.38, 0, 1.2}, 0.0, joints({0, 0})), -0.02},
      // Low over the floor (top face z = 0): link 1's bottom is at p.z - 0.2 - 0.05, 0.01 above
      // it at p.z = 0.26 and 0.01 into it at 0.24 (link 2's bottom, p.z - 0.24, touches there).
      {level({0, 0, 0.26}, 0.0, joints({0, 0})), 0.01},
      {level({0, 0, 0.24}, 0.0, joints({0, 0})), -0.01},
      // Toward the cylinder along +y at yaw pi/2: link 2's cap at y = p.y + 0.94, cylinder side
      // at 1.1: p.y = 0.1 gives 0.06.
      {level({0, 0.1, 1.2}, kPi / 2, joints({0, 0})), 0.06},
      // Under the pitched capsule (axis along x at z = 1.5, lowest line 1.4): base sphere top at
      // p.z + 0.1 with p = (-1, 0, 1.2): 0.1.
      {level({-1, 0, 1.2}, 0.0, joints({kPi / 2, 0})), 0.1},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE("p = " + vec(k.x.p_WB));
    const ClosestPair r = checker.closest_obstacle(k.x);
    ASSERT_TRUE(r.found);
    EXPECT_DISTANCE(r.distance, k.expected);
    EXPECT_EQ(checker.in_collision(k.x), r.distance < 0);
    EXPECT_TRUE(checker.clear_by(k.x, r.distance - 1e-7));
    EXPECT_FALSE(checker.clear_by(k.x, r.distance + 1e-7));
    EXPECT_TRUE(checker.clear_by(k.x, k.expected - kDepth));  // (the upper side)
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Self collision.
//
// A 3-link arm in the horizontal plane (identity mount 0.3 below a sphere base of r 0.1): links
// of a = 0.4, 0.3, 0.2, all r 0.03; in the mount's plane link 1 runs from O = (0, 0) to
// A = (0.4, 0), link 2 from A to B = A + 0.3 (cos q2, sin q2) (q1 = 0), link 3 from B to
// C = B + 0.2 (cos(q2 + q3), sin(q2 + q3)).
// ---------------------------------------------------------------------------------------------

const std::vector<Link> kArm3 = {{0.4, 0.0, 0.0, 0.03}, {0.3, 0.0, 0.0, 0.03}, {0.2, 0.0, 0.0, 0.03}};
const Eigen::Vector3d kMount3(0, 0, -0.3);
Scene arm3_scene() { return make_scene(kSmallSphereBase, "[]", kArm3, kMount3); }

// Folded so that link 3 points straight back at link 1 (q2 + q3 = 3 pi/2: along -y): with
// B.y = 0.3 sin q2, C.y = B.y - 0.2, and C.x = 0.4 + 0.3 cos q2 within link 1's [0, 0.4], link
// 3's end cap faces link 1's side at distance C.y - 0.06. Choosing 0.3 sin q2 = 0.28 (q2 =
// pi - asin(0.28 / 0.3), C.x = 0.4 - 0.3 cos(asin(0.9333)) = 0.2923) gives 0.02; 0.25 gives
// -0.01 (depth r1 + r3 - dist(axes) = 0.06 - 0.05). The base pairs: link 2 and link 3 lie at
// least 0.29 from the base centre horizontally and 0.3 below it: > 0.28 away.
TEST(CollisionPairs, FoldedLinkThreeMeetsLinkOne) {
  const Eigen::Vector3d p(0.5, 0.5, 2), m = p + kMount3;
  CollisionChecker checker(arm3_scene());
  for (double by : {0.28, 0.2 + 0.06 + kTouch, 0.25}) {
    const double gap = by - 0.26;
    SCOPED_TRACE("gap " + num(gap));
    const double q2 = kPi - std::asin(by / 0.3), q3 = 1.5 * kPi - q2;
    const RobotConfiguration x = level(p, 0.0, joints({0, q2, q3}));
    const double cx = 0.4 + 0.3 * std::cos(q2);
    expect_point(link_capsules(checker.model(), x)[2].b_W, m + Eigen::Vector3d(cx, by - 0.2, 0), 1e-12, "C");
    const ClosestPair s = checker.closest_self(x);
    ASSERT_TRUE(s.found);
    EXPECT_EQ(s.robot_part, 1);
    EXPECT_EQ(s.other_part, 3);
    EXPECT_EQ(s.obstacle, -1);
    EXPECT_DISTANCE(s.distance, gap);
    const double tol = gap < 0 ? kTangentPen : kGjkPoint;
    expect_point(s.point_robot_W, m + Eigen::Vector3d(cx, 0.03, 0), tol, "link 1 side");
    expect_point(s.point_other_W, m + Eigen::Vector3d(cx, 0.03 + gap, 0), tol, "link 3 cap");
    EXPECT_EQ(checker.in_collision(x), gap < 0);
    EXPECT_EQ(checker.clear_by(x, 0.0), gap >= 0);
  }
}

// q = (0, pi/2, pi): link 2 runs up from A = (0.4, 0) to (0.4, 0.3), link 3 folds back down on
// it to (0.4, 0.1): links 2 and 3 overlap along their whole length, and links 1 and 2 overlap at
// their joint (as adjacent links always do), but only link 3's cap vs link 1's end counts:
// 0.1 - 0.06 = 0.04. (Base vs link 2: |(0.4, 0, -0.3)| - 0.13 = 0.37.)
TEST(CollisionPairs, AdjacentLinksAreNeverReported) {
  CollisionChecker checker(arm3_scene());
  const Eigen::Vector3d p(0, 0, 1);
  const RobotConfiguration x = level(p, 0.0, joints({0, kPi / 2, kPi}));
  const ClosestPair s = checker.closest_self(x);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.robot_part, 1);
  EXPECT_EQ(s.other_part, 3);
  EXPECT_DISTANCE(s.distance, 0.04);
  EXPECT_FALSE(checker.in_collision(x));
  EXPECT_TRUE(checker.clear_by(x, 0.0));
  // The straight arm: every adjacent pair touches at its joint; the nearest non-adjacent pair is
  // link 1 / link 3, 0.3 - 0.06 = 0.24 apart along the line (vs base / link 2, 0.5 - 0.13).
  const RobotConfiguration straight = level(p, 0.0, joints({0, 0, 0}));
  const ClosestPair t = checker.closest_self(straight);
  EXPECT_EQ(t.robot_part, 1);
  EXPECT_EQ(t.other_part, 3);
  EXPECT_DISTANCE(t.distance, 0.24);
  EXPECT_FALSE(checker.in_collision(straight));
}

// Base (box 0.6 x 0.6 x 0.2, bottom face z = -0.1) over a 2-link arm (a = 0.5, 0.4, r 0.03)
// mounted at z = -0.12 with the identity rotation: link 1 always runs 0.02 under the bottom
// face, so its capsule dips 0.01 into the base, which is never reported (adjacent).
//   q = (0, 0): link 2 from x = 0.5 to 0.9; base vs link 2 = |(0.2, 0.02)| - 0.03 (box edge
//   (0.3, y, -0.1) to link 2's start (0.5, 0, -0.12)).
//   q = (0, pi): link 2 folded back to x = 0.1, under the base: -0.01 (side vs face depth).
TEST(CollisionPairs, BaseVersusLinkOneIgnoredLinkTwoChecked) {
  const Scene scene = make_scene("{type: box, size: [0.6, 0.6, 0.2]}", "[]",
                                 {{0.5, 0.0, 0.0, 0.03}, {0.4, 0.0, 0.0, 0.03}}, {0, 0, -0.12});
  CollisionChecker checker(scene);
  const Eigen::Vector3d p(1, 1, 1);
  const RobotConfiguration straight = level(p, 0.2, joints({0, 0}));
  const ClosestPair s = checker.closest_self(straight);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.robot_part, 0);
  EXPECT_EQ(s.other_part, 2);
  EXPECT_DISTANCE(s.distance, std::hypot(0.2, 0.02) - 0.03);
  EXPECT_FALSE(checker.in_collision(straight));  // link 1 overlaps the base: ignored
  EXPECT_TRUE(checker.clear_by(straight, 0.0));
  const RobotConfiguration folded = level(p, 0.2, joints({0, kPi}));
  const ClosestPair f = checker.closest_self(folded);
  EXPECT_EQ(f.robot_part, 0);
  EXPECT_EQ(f.other_part, 2);
  EXPECT_NEAR(f.distance, -0.01, kDepth);
  EXPECT_NEAR(f.point_robot_W.z(), p.z() - 0.1, kGjkSlack);          // the base's bottom face
  EXPECT_NEAR(f.point_other_W.z(), p.z() - 0.12 + 0.03, kGjkSlack);  // link 2's top
  EXPECT_TRUE(checker.in_collision(folded));
  EXPECT_FALSE(checker.clear_by(folded, 0.0));
  EXPECT_FALSE(checker.clear_by(folded, -1.0));  // self pairs count whatever the clearance

  // self_collision = false: nothing to check.
  CollisionChecker off(scene, CollisionOptions{false, 0.0});
  const ClosestPair o = off.closest_self(folded);
  EXPECT_FALSE(o.found);
  EXPECT_EQ(o.distance, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(off.in_collision(folded));
  EXPECT_TRUE(off.clear_by(folded, 0.0));
}

// A zero-length middle link (DH a = d = 0, a ball at the joint, as in a spherical wrist): links 1
// and 3 both end at that joint, so they touch there in every configuration although nothing
// else is near: straight (q = 0) and bent (q3 = pi/2) the arm is free.
// Once a bug, found by this test and fixed: self pairs are chosen by index (b >= a + 2), so links 1 and 3, joined through the
// zero-length link 2, count as non-adjacent: their capsules overlap at the shared joint (by
// r1 + r3) and in_collision() / clear_by() report a self collision in every configuration.
// Worse, closest_self() does not return for this arm: FCL's signed distance (libccd EPA) of two
// capsules whose segments share an endpoint loops (killed after 300 s; seen in ccdPtNearest
// under GJKSignedDistance), which is why this test does not call it. The same hang happens for a
// sphere base and link 2 when link 1 is zero-length and mounted at the base origin. Pairs joined
// through zero-length links should count as adjacent (or the shared joint be excluded).
TEST(CollisionPairs, ZeroLengthMiddleLinkJoinsItsNeighbours) {
  const std::vector<Link> arm = {{0.4, 0.0, 0.0, 0.03}, {0.0, 0.0, 0.0, 0.03}, {0.2, 0.0, 0.0, 0.03}};
  CollisionChecker checker(make_scene(kSmallSphereBase, "[]", arm, kMount3));
  for (const Eigen::VectorXd& q : {joints({0, 0, 0}), joints({0.3, 0, kPi / 2}), joints({0, 1.0, -2.0})}) {
    SCOPED_TRACE("q = " + vec(Eigen::Vector3d(q)));
    const RobotConfiguration x = level({0, 0, 1}, 0.0, q);
    const std::vector<LinkCapsule> c = link_capsules(checker.model(), x);
    expect_point(c[2].a_W, c[0].b_W, 1e-12, "links 1 and 3 share the joint");
    EXPECT_FALSE(checker.in_collision(x));
    EXPECT_TRUE(checker.clear_by(x, 0.0));
  }
}

// One link: no non-adjacent pair (base / link 1 is adjacent): nothing found.
TEST(CollisionPairs, OneLinkHasNoSelfPairs) {
  CollisionChecker checker(make_scene(kSmallSphereBase, "[]", {{0.5, 0.0, 0.0, 0.05}}, kMount));
  const RobotConfiguration x = level({0, 0, 1}, 0.0, joints({0.3}));
  EXPECT_FALSE(checker.closest_self(x).found);
  EXPECT_EQ(checker.closest_self(x).distance, std::numeric_limits<double>::infinity());
}

// self_margin: the (0, pi/2, pi) fold has link 1 / link 3 0.04 apart: closer than a 0.05 margin
// (in collision, not clear), farther than 0.03 (free). Disabling self collision drops it.
TEST(CollisionPairs, SelfMarginCountsNearSelfPairsAsColliding) {
  const RobotConfiguration x = level({0, 0, 1}, 0.0, joints({0, kPi / 2, kPi}));
  CollisionChecker wide(arm3_scene(), CollisionOptions{true, 0.05});
  EXPECT_DISTANCE(wide.closest_self(x).distance, 0.04);  // not changed by the margin
  EXPECT_TRUE(wide.in_collision(x));
  EXPECT_FALSE(wide.clear_by(x, 0.0));
  CollisionChecker just_above(arm3_scene(), CollisionOptions{true, 0.04 + 1e-6});
  EXPECT_TRUE(just_above.in_collision(x));
  CollisionChecker just_below(arm3_scene(), CollisionOptions{true, 0.04 - 1e-6});
  EXPECT_FALSE(just_below.in_collision(x));
  CollisionChecker narrow(arm3_scene(), CollisionOptions{true, 0.03});
  EXPECT_FALSE(narrow.in_collision(x));
  EXPECT_TRUE(narrow.clear_by(x, 0.0));
  CollisionChecker off(arm3_scene(), CollisionOptions{false, 0.05});
  EXPECT_FALSE(off.in_collision(x));
  EXPECT_FALSE(off.closest_self(x).found);
  // The fold of FoldedLinkThreeMeetsLinkOne at -0.01 is colliding with or without a margin.
  const double q2 = kPi - std::asin(0.25 / 0.3);
  const RobotConfiguration pen = level({0, 0, 1}, 0.0, joints({0, q2, 1.5 * kPi - q2}));
  EXPECT_TRUE(wide.in_collision(pen));
  EXPECT_TRUE(narrow.in_collision(pen));
  EXPECT_FALSE(off.in_collision(pen));
}

// ---------------------------------------------------------------------------------------------
// 6. describe().
// ---------------------------------------------------------------------------------------------

TEST(CollisionPairs, DescribeNamesThePartAndTheObstacle) {
  // Base at (1, 0, 1.2), q = 0: link 2's cap reaches m + 0.94 x = (1.94, 0, 1.0); obstacle 3, a
  // box at (2, 0, 1) 0.1 thick, has its -x face at x = 1.95: 0.01 away. Obstacles 0..2 are far.
  const Scene scene = arm2_scene({obstacle("type: sphere, radius: 0.2", {0.5, -1.25, 2}),
                                  obstacle("type: cylinder, radius: 0.1, length: 1", {-3, -3, 1}),
                                  obstacle("type: capsule, radius: 0.1, length: 1", {3, 3, 1}),
                                  obstacle("type: box, size: [0.1, 0.5, 0.5]", {2, 0, 1})});
  CollisionChecker checker(scene);
  const ClosestPair r = checker.closest_obstacle(level({1, 0, 1.2}, 0.0, joints({0, 0})));
  EXPECT_EQ(r.robot_part, 2);
  EXPECT_EQ(r.obstacle, 3);
  EXPECT_DISTANCE(r.distance, 0.01);
  EXPECT_EQ(describe(r, scene), "link 2 and obstacle 3 (box at (2, 0, 1))");
  // The base under the sphere obstacle 0 (its bottom at z = 1.8, the base's top 0.1 above p).
  const ClosestPair b = checker.closest_obstacle(level({0.5, -1.25, 1.6}, 0.0, joints({0, 0})));
  EXPECT_EQ(b.robot_part, 0);
  EXPECT_EQ(b.obstacle, 0);
  EXPECT_DISTANCE(b.distance, 0.1);
  EXPECT_EQ(describe(b, scene), "base and obstacle 0 (sphere at (0.5, -1.25, 2))");
  // Self pairs name both parts.
  ClosestPair self;
  self.robot_part = 1;
  self.other_part = 3;
  self.obstacle = -1;
  EXPECT_EQ(describe(self, scene), "link 1 and link 3");
  self.robot_part = 0;
  self.other_part = 2;
  EXPECT_EQ(describe(self, scene), "base and link 2");
  const ClosestPair folded =
      CollisionChecker(arm3_scene()).closest_self(level({0, 0, 1}, 0.0, joints({0, kPi / 2, kPi})));
  EXPECT_EQ(describe(folded, arm3_scene()), "link 1 and link 3");
  EXPECT_EQ(part_name(0), "base");
  EXPECT_EQ(part_name(3), "link 3");
}

TEST(CollisionPairs, HoverConfigurationIsLevelAtTheYaw) {
  const RobotConfiguration x = hover_configuration({1, 2, 3}, 0.5, Eigen::VectorXd());
  EXPECT_NEAR(x.R_WB(2, 2), 1.0, 1e-15);
  EXPECT_NEAR(std::atan2(x.R_WB(1, 0), x.R_WB(0, 0)), 0.5, 1e-15);
}

}  // namespace
}  // namespace amflat
