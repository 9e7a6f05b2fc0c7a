// Separations measured only where they can matter (collision/separation_sweep.hpp): the
// displacement bounds against separations measured at both configurations, the sweep on a
// known sequence, and the motion check and the audit against measuring every sample.
#include "amflat/collision/separation_sweep.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/verification/trajectory_audit.hpp"

#include "plan_detail.hpp"  // src/plan: check_motion

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace amflat {
namespace {

// A k = 3 arm with a mount offset under a box base, among three obstacles.
Scene arm_scene() {
  return parse_scene(R"(
name: sweep
robot:
  base: {mass: 2.7, inertia: [0.03, 0.03, 0.05], collision: {type: box, size: [0.5, 0.4, 0.12]}}
  limits: {thrust: [2, 80], tilt_max: 0.6, base_torque: [4, 4, 2]}
  arm:
    mount: {xyz: [0.05, 0.02, -0.1], rpy: [1.5707963267948966, 0, 0]}
    links:
      - {dh: {a: 0.25, alpha: 0.7}, mass: 0.25, com: [-0.125, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
      - {dh: {a: 0.2, d: 0.05}, mass: 0.25, com: [-0.1, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.03,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
      - {dh: {a: 0.15, alpha: -1.2}, mass: 0.2, com: [-0.07, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 5]}
  clearance: 0.05
  obstacles:
    - {type: box, size: [0.4, 0.4, 0.4], xyz: [0.6, 0.1, 1.0]}
    - {type: cylinder, radius: 0.1, length: 1.5, xyz: [-0.5, -0.4, 1.0]}
    - {type: sphere, radius: 0.15, xyz: [0.1, 0.6, 1.3]}
task:
  start: {xyz: [0, 0, 1], q: [0, 0, 0]}
  goal: {xyz: [2, 0, 1], q: [0, 0, 0]}
)",
                     "<test>");
}

RobotConfiguration random_configuration(std::mt19937& random, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RobotConfiguration x;
  x.p_WB = Eigen::Vector3d(u(random), u(random), 1.0 + u(random)) * spread;
  x.p_WB.z() += 1.0 - spread;
  x.R_WB = rotation_from_rpy(Eigen::Vector3d(u(random), u(random), 3.0 * u(random)) * spread);
  x.q = Eigen::Vector3d(u(random), u(random), u(random)) * 3.0 * spread;
  return x;
}

// Moved by the base position, its attitude, the joints or all three (kind 0..3), each term of
// the bound alone.
RobotConfiguration nudged(const RobotConfiguration& x, std::mt19937& random, double size, int kind) {
  std::uniform_real_distribution<double> u(-size, size);
  RobotConfiguration y = x;
  if (kind == 0 || kind == 3) y.p_WB += Eigen::Vector3d(u(random), u(random), u(random));
  if (kind == 1 || kind == 3) y.R_WB = x.R_WB * rotation_from_rpy(Eigen::Vector3d(u(random), u(random), u(random)));
  if (kind == 2 || kind == 3)
    for (int j = 0; j < 3; ++j) y.q[j] += u(random);
  return y;
}

TEST(DisplacementBound, NoSeparationChangesByMoreThanTheBound) {
  const Scene scene = arm_scene();
  CollisionChecker checker(scene);
  const double reach = robot_reach(scene, checker.model());
  std::mt19937 random(11);
  int compared = 0, self_compared = 0;
  double tightest = 0.0;  // the largest change over its bound seen
  for (int trial = 0; trial < 3000; ++trial) {
    const RobotConfiguration a = random_configuration(random, 1.0);
    const RobotConfiguration b = nudged(a, random, trial % 3 == 0 ? 0.3 : 0.02, trial % 4);
    const double da = checker.obstacle_separation(a), db = checker.obstacle_separation(b);
    if (da >= 0.0 && db >= 0.0) {  // both measured (not an overlap marker)
      const double bound = displacement_bound(a, b, reach);
      EXPECT_LE(std::abs(da - db), bound + 1e-9) << trial;
      if (bound > 0.0) tightest = std::max(tightest, std::abs(da - db) / bound);
      ++compared;
    }
    const double sa = checker.self_separation(a), sb = checker.self_separation(b);
    if (sa >= 0.0 && sb >= 0.0) {
      EXPECT_LE(std::abs(sa - sb), self_displacement_bound(a, b, reach) + 1e-9) << trial;
      ++self_compared;
    }
  }
  EXPECT_GT(compared, 1500);
  EXPECT_GT(self_compared, 1500);
  EXPECT_GT(tightest, 0.2);  // a bound this loose would skip nothing
  // The base moved alone changes no self separation, and the bound says so.
  RobotConfiguration a = random_configuration(random, 1.0), b = a;
  b.p_WB.x() += 0.3;
  b.R_WB = rotation_from_rpy(Eigen::Vector3d(0.2, 0.1, 0.5)) * a.R_WB;
  EXPECT_EQ(self_displacement_bound(a, b, reach), 0.0);
  EXPECT_NEAR(checker.self_separation(a), checker.self_separation(b), 1e-9);
}

// Every (part, obstacle) separation the optimizer's rows measure (the part itself, each of a
// link's covering spheres, each core) changes by at most max_part_displacement, on the DH arm
// above and on a URDF arm with real shapes (meshes) off its links' axes, and somewhere by
// nearly that much.
TEST(MaxPartDisplacement, NoPairSeparationChangesByMoreThanTheBound) {
  for (const Scene& scene : {arm_scene(), load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/urdf_claw_pole.yaml")}) {
    CollisionChecker checker(scene);
    const Model& model = checker.model();
    std::vector<PartObstaclePair> pairs;
    for (int o = 0; o < checker.obstacle_count(); ++o) {
      pairs.push_back({0, o, false});
      pairs.push_back({0, o, true});
      for (int link = 1; link <= model.dof(); ++link) {
        pairs.push_back({link, o, false});
        pairs.push_back({link, o, true});
        for (int sphere = 0; sphere < checker.sphere_count(link); ++sphere) pairs.push_back({link, o, false, -1, sphere});
      }
    }
    std::mt19937 random(5);
    int compared = 0;
    double tightest = 0.0;
    std::vector<ClosestPair> at_a, at_b;
    for (int trial = 0; trial < 600; ++trial) {
      RobotConfiguration a = random_configuration(random, 1.0);
      a.q = a.q.head(model.dof()).eval();
      a.p_WB += scene.task.start.xyz_W - Eigen::Vector3d(0, 0, 1);  // among the obstacles
      RobotConfiguration b = nudged(a, random, trial % 3 == 0 ? 0.3 : 0.03, trial % 4);
      b.q = b.q.head(model.dof()).eval();
      const double bound = checker.max_part_displacement(a, b);
      for (const PartObstaclePair& pair : pairs) {
        if (!checker.pair_separations(a, {pair}, at_a) || !checker.pair_separations(b, {pair}, at_b)) continue;
        const double change = std::abs(at_a[0].distance - at_b[0].distance);
        EXPECT_LE(change, bound + 1e-9) << trial << " part " << pair.part << " obstacle " << pair.obstacle;
        if (bound > 0.0) tightest = std::max(tightest, change / bound);
        ++compared;
      }
    }
    EXPECT_GT(compared, 5000);
    EXPECT_GT(tightest, 0.5);
  }
}

TEST(SeparationSweep, FindsTheMinimumAndEveryValueBelowAThresholdWithFewMeasurements) {
  // A separation 1.2-Lipschitz in the index, whose minimum is a dip between two coarse samples.
  const std::size_t count = 2000;
  auto value = [](std::size_t i) {
    const double x = static_cast<double>(i);
    return 40.0 + 30.0 * std::sin(x / 150.0) - std::max(0.0, 55.0 - std::abs(x - 1317.0));
  };
  double best = std::numeric_limits<double>::infinity();
  std::size_t measurements = 0;
  const std::vector<char> measured = sweep_separations(
      count,
      [&](std::size_t i) {
        ++measurements;
        best = std::min(best, value(i));
        return value(i);
      },
      [](std::size_t m, std::size_t i) { return 1.2 * std::abs(static_cast<double>(i) - static_cast<double>(m)); },
      [&](std::size_t, double lower) { return lower <= best || lower < 12.0; });
  double brute = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < count; ++i) {
    brute = std::min(brute, value(i));
    if (value(i) < 12.0) {
      EXPECT_TRUE(measured[i]) << i;  // every value below the threshold was seen
    }
  }
  EXPECT_EQ(best, brute);
  EXPECT_EQ(brute, value(1317));
  EXPECT_TRUE(measured[1317]);
  EXPECT_LT(measurements, count / 4);
}

// The shipped forest plan, and the same trajectory moved 0.35 m sideways into the trees.
struct ForestMotion : ::testing::Test {
  static void SetUpTestSuite() {
    scene = new Scene(load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/forest.yaml"));
    PlanOptions options;
    options.track = false;
    result = new PlanResult(plan_trajectory(*scene, options));
  }
  static void TearDownTestSuite() {
    delete result;
    delete scene;
  }
  static Scene* scene;
  static PlanResult* result;
};
Scene* ForestMotion::scene = nullptr;
PlanResult* ForestMotion::result = nullptr;

TEST_F(ForestMotion, TheMotionCheckFindsWhatEverySampleWouldShow) {
  ASSERT_TRUE(result->feasible) << result->failure;
  CollisionChecker checker(*scene);
  const PolynomialFlatTrajectory& trajectory = *result->optimization.trajectory;
  for (const double dt : {0.002, 0.0007}) {
    const CollisionRound round = plan_detail::check_motion(*scene, checker, trajectory, dt);
    // Every sample, measured.
    Model model = make_model(*scene);
    double best = std::numeric_limits<double>::infinity(), best_t = 0.0;
    const int steps = static_cast<int>(std::ceil(trajectory.end_time() / dt));
    for (int i = 0; i <= steps; ++i) {
      const double t = std::min(trajectory.end_time(), i * dt);
      set_payload_mass(model, trajectory.payload_at(t));
      const FlatnessMap map = flatness_pose(model, trajectory.at(t));
      const double d = std::max(0.0, checker.obstacle_separation({map.p_WB, map.R_WB, map.q}));
      if (d < best) best = d, best_t = t;
    }
    EXPECT_EQ(round.min_clearance, best);
    EXPECT_EQ(round.time, best_t);
    EXPECT_TRUE(round.segments.empty());
    EXPECT_GT(best, scene->world.clearance);
  }
}

TEST_F(ForestMotion, TheAuditOfATrajectoryThroughTheTreesCountsEveryContactSample) {
  ASSERT_TRUE(result->feasible) << result->failure;
  CollisionChecker checker(*scene);
  for (const double shift : {0.0, 0.35, -0.6}) {
    std::vector<TrajectorySample> samples = result->samples;
    for (TrajectorySample& s : samples) s.p_WB.y() += shift;
    AuditOptions options;
    options.clearance_stride = 1;
    const TrajectoryAudit audit = audit_trajectory(*scene, checker, samples, options);
    int contacts = 0;
    double best = std::numeric_limits<double>::infinity(), best_t = 0.0;
    for (const TrajectorySample& s : samples) {
      const double d = checker.obstacle_separation({s.p_WB, rotation_from_rpy(s.rpy), s.q});
      if (d < 0.0) ++contacts;
      if (std::max(d, 0.0) < best) best = std::max(d, 0.0), best_t = s.t;
    }
    EXPECT_EQ(audit.obstacle_contact_samples, contacts) << shift;
    const ConstraintMargin* clearance = nullptr;
    for (const ConstraintMargin& c : audit.constraints)
      if (c.name == "clearance") clearance = &c;
    ASSERT_NE(clearance, nullptr);
    EXPECT_EQ(clearance->worst, best) << shift;
    EXPECT_EQ(clearance->time, best_t) << shift;
    if (shift != 0.0) {
      EXPECT_GT(contacts, 0) << shift;  // the moved ones do hit the trees
    }
  }
}

}  // namespace
}  // namespace amflat
