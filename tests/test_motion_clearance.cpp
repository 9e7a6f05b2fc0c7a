// Clearance of the real motion in the optimizer: the checker's pair separations (of parts and
// of their cores) against analytic distances, the clearance rows' gradient through the
// flatness map against finite differences of separations measured at perturbed flat outputs,
// and path shaping: a free waypoint's joint detour is taken out by the travel term.
#include "amflat/collision/collision_checker.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/scene/scene_loader.hpp"

#include "clearance_rows.hpp"
#include "flat_segments.hpp"
#include "trajectory_program.hpp"
#include "stall_watch.hpp"  // src/optimization

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <fstream>
#include <sstream>
#include <random>

namespace amflat {
namespace {

// A k = 2 arm (links 0.25 m and 0.2 m along x_B, 0.1 m below the base, joint axes along y)
// under a 0.3 m radius, 0.1 m tall cylinder base, with the given obstacles.
Scene arm_scene(const std::string& obstacles) {
  return parse_scene(R"(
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
  clearance: 0.05
  obstacles: )" + obstacles + R"(
task:
  start: {xyz: [0, 0, 1], q: [0, 0]}
  goal: {xyz: [2, 0, 1], q: [0, 0]}
)",
                     "<test>");
}

TEST(PairSeparations, PartsAndCoresMatchAnalyticDistances) {
  // A sphere of radius 0.1 at (0.35, 0, 0.65): 0.25 below link 2's axis, 0.65 + 0.3 = ... from the base.
  const Scene scene = arm_scene("[{type: sphere, radius: 0.1, xyz: [0.35, 0, 0.65]}]");
  CollisionChecker checker(scene);
  const RobotConfiguration x = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(0.0, 0.0));
  std::vector<ClosestPair> out;
  ASSERT_TRUE(checker.pair_separations(x, {{2, 0, false}, {2, 0, true}, {0, 0, false}, {0, 0, true}}, out));
  EXPECT_NEAR(out[0].distance, 0.25 - 0.1 - 0.02, 1e-8);  // the link capsule
  EXPECT_NEAR(out[1].distance, 0.25 - 0.1 - 0.02, 1e-8);  // its core: the same while the axis is clear
  // The base cylinder (radius 0.3, half height 0.05) against the sphere: its bottom rim edge
  // at (0.3, 0, 0.95) is closest to the centre (0.35, 0, 0.65).
  EXPECT_NEAR(out[2].distance, std::hypot(0.05, 0.3) - 0.1, 1e-7);
  // The base's core: the base origin less the cylinder's circumradius hypot(0.3, 0.05).
  EXPECT_NEAR(out[3].distance, std::hypot(0.35, 0.35) - 0.1 - std::hypot(0.3, 0.05), 1e-7);
  EXPECT_LE(out[3].distance, out[2].distance);  // conservative
  EXPECT_EQ(out[0].robot_part, 2);
  EXPECT_EQ(out[0].obstacle, 0);
  // Lowered by 0.14 the link dips 0.01 into the sphere: no separation, but its core (the axis,
  // 0.11 above the sphere's centre) still has one, the signed distance -0.01.
  const RobotConfiguration low = hover_configuration({0, 0, 0.86}, 0.0, Eigen::Vector2d(0.0, 0.0));
  EXPECT_FALSE(checker.pair_separations(low, {{2, 0, false}}, out));
  ASSERT_TRUE(checker.pair_separations(low, {{2, 0, true}}, out));
  EXPECT_NEAR(out[0].distance, -0.01, 1e-8);
  // Near obstacles, nearest first, within the radius only.
  EXPECT_EQ(checker.obstacles_near(x, 2, 0.2), std::vector<int>{0});
  EXPECT_TRUE(checker.obstacles_near(x, 2, 0.1).empty());
}

// Flat outputs of a tilted, moving, bending instant (accelerating: roll and pitch non-zero).
FlatOutputs moving_instant(std::mt19937& random) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FlatOutputs s;
  s.c[0] = Eigen::Vector3d(0.05 * u(random), 0.05 * u(random), 1.0 + 0.05 * u(random));
  for (int n = 1; n <= 4; ++n) s.c[n] = Eigen::Vector3d(u(random), u(random), 0.3 * u(random)) * (n == 2 ? 3.0 : 1.0);
  s.yaw = {0.4 * u(random), 0.5 * u(random), 0.5 * u(random)};
  for (int n = 0; n < 3; ++n) s.eta[n] = Eigen::Vector2d(0.4 * u(random), 0.4 * u(random)) * (n == 0 ? 1.0 : 0.5);
  return s;
}

// The flat output's column j moved by h.
FlatOutputs moved(FlatOutputs s, int j, double h) {
  if (j < 15) s.c[j / 3][j % 3] += h;
  else if (j < 18) s.yaw[j - 15] += h;
  else s.eta[(j - 18) / 2][(j - 18) % 2] += h;
  return s;
}

TEST(ClearanceRows, GradientMatchesFiniteDifferencesOfMeasuredSeparations) {
  // A box below and beside the arm, a sphere and a cylinder in front of the base: every part
  // has a pair with a distinct closest feature (face, edge, curved surface).
  const Scene scene = arm_scene(
      "[{type: box, size: [0.4, 0.4, 0.2], xyz: [0.45, 0.1, 0.6]},"
      " {type: sphere, radius: 0.1, xyz: [-0.6, 0.2, 1.1]},"
      " {type: cylinder, radius: 0.1, length: 1.0, xyz: [0.2, -0.7, 1.0]}]");
  CollisionChecker checker(scene);
  const Model model = make_model(scene);
  std::vector<detail::PartObstacle> pairs;
  for (int part = 0; part <= 2; ++part)
    for (int obstacle = 0; obstacle < 3; ++obstacle)
      for (bool core : {false, true}) pairs.push_back({part, obstacle, core});
  // The arm against itself: link 2 and the base (a self pair moves with the joints only).
  ASSERT_EQ(checker.self_pairs().size(), 1u);
  pairs.push_back(checker.self_pairs()[0]);
  std::mt19937 random(7);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const FlatOutputs sigma = moving_instant(random);
    const FlatnessJacobian map = flatness_map_with_jacobian(model, sigma);
    ASSERT_EQ(map.value.singularity, Singularity::None);
    // The motion-only map (what the NLP's clearance points use) has the same pose and Jacobian.
    const FlatnessJacobian motion = flatness_motion_with_jacobian(model, sigma);
    EXPECT_EQ((motion.jacobian.topRows(FlatnessJacobian::kThrust) - map.jacobian.topRows(FlatnessJacobian::kThrust)).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(motion.value.p_WB, map.value.p_WB);
    // And the motion-only map without derivatives (the motion check's) the full map's motion.
    const FlatnessMap pose = flatness_motion(model, sigma), full = flatness_map(model, sigma);
    EXPECT_EQ(pose.p_WB, full.p_WB);
    EXPECT_EQ(pose.R_WB, full.R_WB);
    EXPECT_EQ(pose.w_B, full.w_B);
    EXPECT_EQ(pose.thrust, full.thrust);
    EXPECT_EQ(motion.value.rpy, map.value.rpy);
    Eigen::VectorXd values;
    Eigen::MatrixXd jacobian;
    if (!detail::clearance_rows(checker, model, map, pairs, values, jacobian)) continue;  // an overlap
    // Independently: the separation measured at the map of the moved flat outputs.
    auto separations = [&](const FlatOutputs& s) {
      const FlatnessMap m = flatness_map(model, s);
      std::vector<ClosestPair> out;
      EXPECT_TRUE(checker.pair_separations({m.p_WB, m.R_WB, m.q}, pairs, out));
      Eigen::VectorXd d(static_cast<Eigen::Index>(out.size()));
      for (std::size_t i = 0; i < out.size(); ++i) d[static_cast<Eigen::Index>(i)] = out[i].distance;
      return d;
    };
    EXPECT_LT((separations(sigma) - values).cwiseAbs().maxCoeff(), 1e-12);
    const double h = 1e-4;  // GJK's 1e-10 tolerance would dominate a smaller step
    for (int j = 0; j < flat_output_count(2); ++j) {
      const Eigen::VectorXd fd = (separations(moved(sigma, j, h)) - separations(moved(sigma, j, -h))) / (2 * h);
      for (Eigen::Index i = 0; i < fd.size(); ++i)
        // GJK's closest points are exact to about 1e-5 m where its distance is exact to 1e-10,
        // and where two flat faces are nearly parallel (the base cylinder's bottom over the
        // box) the closest point wanders over the face: the envelope gradient's rotational part
        // inherits that, to about 1e-3 (a wrong axis, sign or frame is off by O(1)).
        EXPECT_NEAR(jacobian(i, j), fd[i], 2e-3 * std::max(1.0, std::abs(fd[i]))) << "trial " << trial << " pair " << i << " column " << j;
    }
    ++compared;
  }
  EXPECT_GE(compared, 15);
}

// The same through an occupancy map (FCL's octree, its nearest points swapped back): two solid
// blocks of 5 cm voxels, below the arm and behind the base; the cores' and the covering
// spheres' rows (the optimizer's pairs) against finite differences.
TEST(ClearanceRows, MapGradientMatchesFiniteDifferencesOfMeasuredSeparations) {
  Scene scene = arm_scene("[]");
  std::vector<Eigen::Vector3d> points;
  auto block = [&](Eigen::Vector3i lo, Eigen::Vector3i hi) {
    for (int i = lo.x(); i < hi.x(); ++i)
      for (int j = lo.y(); j < hi.y(); ++j)
        for (int k = lo.z(); k < hi.z(); ++k) points.push_back((Eigen::Vector3d(i, j, k) + Eigen::Vector3d::Constant(0.5)) * 0.05);
  };
  block({5, -2, 10}, {13, 6, 14});    // x in [0.25, 0.65], y in [-0.1, 0.3], z in [0.5, 0.7]
  // Not as near the base as the first block (0.45 m): a tie would be a kink in the distance.
  block({-20, 0, 18}, {-14, 6, 24});  // x in [-1.0, -0.7], y in [0, 0.3], z in [0.9, 1.2]
  scene.world.maps.push_back(std::make_shared<OccupancyMap>(voxelize_points(points, 0.05)));
  CollisionChecker checker(scene);
  const Model model = make_model(scene);
  std::vector<detail::PartObstacle> pairs;
  for (int part = 0; part <= 2; ++part) pairs.push_back({part, 0, true});
  for (int link = 1; link <= 2; ++link)
    for (int j = 0; j < checker.sphere_count(link); ++j) pairs.push_back({link, 0, false, -1, j});
  std::mt19937 random(7);
  int compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const FlatOutputs sigma = moving_instant(random);
    const FlatnessJacobian map = flatness_map_with_jacobian(model, sigma);
    Eigen::VectorXd values;
    Eigen::MatrixXd jacobian;
    if (!detail::clearance_rows(checker, model, map, pairs, values, jacobian)) continue;  // an overlap
    auto separations = [&](const FlatOutputs& s) {
      const FlatnessMap m = flatness_map(model, s);
      std::vector<ClosestPair> out;
      EXPECT_TRUE(checker.pair_separations({m.p_WB, m.R_WB, m.q}, pairs, out));
      Eigen::VectorXd d(static_cast<Eigen::Index>(out.size()));
      for (std::size_t i = 0; i < out.size(); ++i) d[static_cast<Eigen::Index>(i)] = out[i].distance;
      return d;
    };
    const double h = 1e-4;
    for (int j = 0; j < flat_output_count(2); ++j) {
      const Eigen::VectorXd fd = (separations(moved(sigma, j, h)) - separations(moved(sigma, j, -h))) / (2 * h);
      for (Eigen::Index i = 0; i < fd.size(); ++i)
        EXPECT_NEAR(jacobian(i, j), fd[i], 2e-3 * std::max(1.0, std::abs(fd[i]))) << "trial " << trial << " pair " << i << " column " << j;
    }
    ++compared;
  }
  EXPECT_GE(compared, 15);
}

TEST(ClearanceRows, ASelfPairIsBlindToTheBaseMotion) {
  const Scene scene = arm_scene("[]");
  CollisionChecker checker(scene);
  const Model model = make_model(scene);
  std::mt19937 random(3);
  const FlatnessJacobian map = flatness_map_with_jacobian(model, moving_instant(random));
  Eigen::VectorXd values;
  Eigen::MatrixXd jacobian;
  ASSERT_TRUE(detail::clearance_rows(checker, model, map, checker.self_pairs(), values, jacobian));
  EXPECT_EQ(jacobian.leftCols(18).cwiseAbs().maxCoeff(), 0.0);  // CoM and yaw: the whole robot moves
  EXPECT_GT(jacobian.rightCols(6).cwiseAbs().maxCoeff(), 0.1);   // the joints fold it
}

TEST(PairSeparations, ASelfPairsCoreIsTheLinkItselfWhileApartAndGoesOnBelowZeroThroughAnOverlap) {
  // The base against link 2 over a grid of joint angles: where the two are apart, the core
  // pair (link 2's axis grown by its radius) measures the capsule's own separation; where the
  // capsule overlaps the base and its axis does not, the core pair has a negative value.
  const Scene scene = arm_scene("[]");
  CollisionChecker checker(scene);
  ASSERT_EQ(checker.self_pairs().size(), 1u);
  const PartObstaclePair pair = checker.self_pairs()[0], core{2, -1, true, 0};
  ASSERT_EQ(pair.part, 0);
  ASSERT_EQ(pair.other_part, 2);
  int apart = 0, overlapping = 0;
  std::vector<ClosestPair> a, b;
  for (double q1 = -3.0; q1 <= 3.0; q1 += 0.25)
    for (double q2 = -3.0; q2 <= 3.0; q2 += 0.25) {
      const RobotConfiguration x = hover_configuration({0, 0, 1}, 0.0, Eigen::Vector2d(q1, q2));
      const bool capsule = checker.pair_separations(x, {pair}, a);
      if (!checker.pair_separations(x, {core}, b)) continue;  // the axis itself in the base
      if (capsule) {
        // The same to GJK's accuracy against the cylinder: about 1e-7 m, and up to 5 % of a
        // separation below a millimetre, where GJK errs high on the full capsule.
        ++apart;
        EXPECT_NEAR(b[0].distance, a[0].distance, 1e-6 + 0.05 * a[0].distance) << q1 << " " << q2;
        EXPECT_LE(b[0].distance, a[0].distance + 1e-7) << q1 << " " << q2;
      } else {
        ++overlapping;
        EXPECT_LT(b[0].distance, 1e-9) << q1 << " " << q2;
      }
    }
  EXPECT_GT(apart, 100);
  EXPECT_GT(overlapping, 3);
}

// Knots: rests at the ends with q1 = 0, a planner waypoint between them with q1 = 1 (a
// sampling planner's detour).
std::vector<TrajectoryKnot> detour_knots() {
  std::vector<TrajectoryKnot> knots(3);
  const Eigen::Vector3d p[3] = {{0, 0, 1}, {1, 0.2, 1.2}, {2, 0, 1}};
  for (int i = 0; i < 3; ++i) {
    knots[i].p_WB = p[i];
    knots[i].q = Eigen::Vector2d(i == 1 ? 1.0 : 0.0, 0.0);
    knots[i].rest = knots[i].exact = i != 1;
  }
  return knots;
}

TEST(PathShaping, TheTravelTermTakesOutAJointDetourAndTheTrajectoryIsNoLonger) {
  const Scene scene = arm_scene("[]");
  OptimizerOptions fixed;
  const OptimizationResult before = optimize_trajectory(scene, detour_knots(), fixed);
  ASSERT_TRUE(before.converged) << before.status;
  OptimizerOptions shaped;
  shaped.shape_path = true;
  const OptimizationResult after = optimize_trajectory(scene, detour_knots(), shaped);
  ASSERT_TRUE(after.converged) << after.status;
  ASSERT_EQ(after.knots.size(), 3u);
  EXPECT_NEAR(before.knots[1].q[0], 1.0, 1e-12);  // fixed knots stay
  EXPECT_LT(std::abs(after.knots[1].q[0]), 0.2) << "the joint still swings to " << after.knots[1].q[0];
  EXPECT_LE(after.duration, before.duration * (1.0 + 1e-6));
  // The ends are task points: passed exactly.
  EXPECT_NEAR((after.knots[0].p_WB - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  const Model model = make_model(scene);
  const FlatnessMap end = flatness_map(model, after.trajectory->at(after.trajectory->end_time()));
  EXPECT_LT((end.p_WB - Eigen::Vector3d(2, 0, 1)).norm(), 1e-9);
  // The moved knot's recorded base origin is where the trajectory passes it.
  const FlatnessMap mid = flatness_map(model, after.trajectory->at(after.knot_times[1]));
  EXPECT_LT((mid.p_WB - after.knots[1].p_WB).norm(), 1e-12);
}

// The closest obstacle along the real motion at 2 ms (-1: contact), measured independently of
// the optimizer's rows.
double dense_closest(const Scene& scene, CollisionChecker& checker, const PolynomialFlatTrajectory& trajectory) {
  const Model model = make_model(scene);
  double closest = 1e9;
  for (double t = 0.0; t <= trajectory.end_time(); t += 2e-3) {
    const FlatnessMap m = flatness_map(model, trajectory.at(t));
    const RobotConfiguration x{m.p_WB, m.R_WB, m.q};
    closest = std::min(closest, checker.in_collision(x) ? -1.0 : checker.obstacle_separation(x));
  }
  return closest;
}

// A box standing between the two rests, below the straight line, and a waypoint above it: the
// shaped path keeps every part clear at the collocation points, and an independent dense check
// of the real motion (closest obstacle at 2 ms) finds it clear of contact.
TEST(PathShaping, ClearanceRowsKeepTheRealMotionClearOfTheObstacle) {
  const Scene scene = arm_scene("[{type: box, size: [0.3, 1.0, 1.0], xyz: [1.0, 0.0, 0.3]}]");
  CollisionChecker checker(scene);
  std::vector<TrajectoryKnot> knots = detour_knots();
  knots[1].p_WB = {1.0, 0.0, 1.2};
  knots[1].q = Eigen::Vector2d(-0.3, 0.0);
  OptimizerOptions o;
  o.shape_path = true;
  const OptimizationResult r = optimize_trajectory(scene, knots, o, {}, {}, nullptr, &checker);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_GT(r.clearance_rows, 0);
  // Without the rows the same knots run the arm into the box.
  const OptimizationResult blind = optimize_trajectory(scene, knots, o);
  ASSERT_TRUE(blind.converged) << blind.status;
  EXPECT_LT(dense_closest(scene, checker, *blind.trajectory), 0.01);
  // With them no contact; between collocation points (0.1 m of motion apart) the motion may
  // come closer than world.clearance by up to half a spacing (plan's motion check adds points
  // there), so the dense check asks for clear of contact and half the clearance.
  EXPECT_GT(dense_closest(scene, checker, *r.trajectory), 0.025);
}

// A waypoint high above a sphere, and the pairs picked within a narrow horizon (0.05 m) of
// the start trajectory, which keeps well away from the sphere: the shaped path pulls the
// waypoint down onto it. With the pairs picked once, the solve has no row for the sphere and
// runs the robot into it; with the pairs picked again where the iterates moved (update_pairs)
// the same solve keeps the real motion clear, by an independent dense check.
TEST(PathShaping, AnObstacleTheStartKeptFarFromGetsItsRowsInTheSameSolve) {
  const Scene scene = arm_scene("[{type: sphere, radius: 0.15, xyz: [1.0, 0.0, 1.2]}]");
  CollisionChecker checker(scene);
  std::vector<TrajectoryKnot> knots = detour_knots();
  knots[1].p_WB = {1.0, 0.0, 1.85};
  knots[1].q = Eigen::Vector2d(0.0, 0.0);
  OptimizerOptions o;
  o.shape_path = true;
  o.clearance_horizon = 0.05;
  o.solver = "sqp";
  o.update_pairs = false;
  const OptimizationResult once = optimize_trajectory(scene, knots, o, {}, {}, nullptr, &checker);
  ASSERT_TRUE(once.converged) << once.status;
  EXPECT_LT(dense_closest(scene, checker, *once.trajectory), 0.0) << "the solve without the sphere's rows should run into it";
  o.update_pairs = true;
  const OptimizationResult updated = optimize_trajectory(scene, knots, o, {}, {}, nullptr, &checker);
  ASSERT_TRUE(updated.converged) << updated.status;
  EXPECT_EQ(updated.solves, 1);
  EXPECT_GT(updated.clearance_rows, 0);
  // Clear of contact and within half the clearance between points (as the test above), and
  // the sphere binds: the waypoint came down as far as the clearance lets it.
  const double closest = dense_closest(scene, checker, *updated.trajectory);
  EXPECT_GT(closest, 0.025);
  EXPECT_LT(closest, 0.1);
}

// After the pairs of some clearance points change (update_pairs), the program evaluates only
// their rows and moves the others' to their new places: the same values and Jacobian, to
// the bit, as a program evaluated from scratch with the new pairs.
TEST(TrajectoryProgram, RowsEvaluatedAfterAPairsChangeEqualAFreshEvaluation) {
  const Scene scene = arm_scene(
      "[{type: sphere, radius: 0.15, xyz: [1.0, 0.0, 1.2]}, {type: box, size: [0.3, 0.3, 0.3], xyz: [0.5, 0.6, 1.3]}]");
  CollisionChecker checker(scene);
  const Model model = make_model(scene);
  const LimitSet limits(scene);
  // Rest, a moving middle knot (its CoM a value), rest.
  detail::FlatSegments seg(2, std::vector<Eigen::Vector3d>(3, Eigen::Vector3d::Zero()));
  detail::ProgramData d(seg);
  d.x_fixed = Eigen::VectorXd::Zero(seg.variables());
  d.free.assign(static_cast<std::size_t>(seg.variables()), false);
  const Eigen::Vector3d c[3] = {{0, 0, 1}, {1, 0.1, 1.7}, {2, 0, 1}};
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 3; ++i) d.x_fixed[seg.com_index(i, 0, a)] = c[i][a];
    for (int j = 1; j <= 4; ++j) d.free[static_cast<std::size_t>(seg.com_index(1, j, a))] = true;
    d.values.push_back(seg.com_index(1, 0, a));
  }
  d.values_start = Eigen::Vector3d(c[1]);
  d.values_lower = Eigen::Vector3d::Constant(-10);
  d.values_upper = Eigen::Vector3d::Constant(10);
  d.T_start = Eigen::Vector2d(2.0, 2.2);
  d.T_lower = Eigen::Vector2d::Constant(0.1);
  d.T_upper = Eigen::Vector2d::Constant(10);
  d.segment_models = {model, model};
  d.limits = &limits;
  d.points = {{0, 0.0}, {0, 0.5}, {1, 0.5}, {1, 1.0}};
  d.checker = &checker;
  d.threads = 1;
  for (int i = 0; i < 6; ++i) d.clearance_points.push_back({i / 3, (i % 3) / 2.0});
  detail::ClearancePairs& pairs = d.clearance;
  pairs.per_segment.assign(2, {});
  pairs.per_point.assign(6, {});
  pairs.lower.assign(6, {});
  pairs.rows.assign(6, {});
  pairs.picked_at.assign(6, std::nullopt);
  // The base against the sphere at every point.
  for (int i = 0; i < 6; ++i) {
    pairs.per_point[i] = {{0, 0, false}};
    pairs.lower[i] = {0.06};
    pairs.rows[i] = {{0}};
  }
  detail::TrajectoryProgram program(d);
  Eigen::VectorXd at(5);
  at << 2.0, 2.2, c[1];
  ASSERT_TRUE(program.set_point(at.data()));
  ASSERT_TRUE(program.evaluate_rows());
  const Eigen::Index rows_before = program.row_values().size();
  // Point 1: the box joins the base's row; point 4: link 2's first sphere against the box, a
  // row of its own (the rows after it move down by one).
  pairs.per_point[1].push_back({0, 1, false});
  pairs.lower[1].push_back(0.06);
  pairs.rows[1] = {{0, 1}};
  pairs.per_point[4].push_back({2, 1, false, -1, 0});
  pairs.lower[4].push_back(0.06);
  pairs.rows[4] = {{0}, {1}};
  program.rows_changed({1, 4});
  ASSERT_TRUE(program.set_point(at.data()));
  ASSERT_TRUE(program.evaluate_rows());
  EXPECT_EQ(program.row_values().size(), rows_before + 1);
  detail::TrajectoryProgram fresh(d);
  ASSERT_TRUE(fresh.set_point(at.data()));
  ASSERT_TRUE(fresh.evaluate_rows());
  ASSERT_EQ(program.row_values().size(), fresh.row_values().size());
  EXPECT_EQ(program.row_values(), fresh.row_values());
  EXPECT_EQ(program.row_jacobian(), fresh.row_jacobian());
  // The poses of the points, as the fresh evaluation has them.
  ASSERT_EQ(program.clearance_poses().size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    ASSERT_TRUE(program.clearance_poses()[i] && fresh.clearance_poses()[i]);
    EXPECT_EQ(program.clearance_poses()[i]->p_WB, fresh.clearance_poses()[i]->p_WB);
  }
  // Values alone after a change: the fresh values too (the values' own path, to rounding).
  pairs.per_point[5].push_back({1, 1, true});
  pairs.lower[5].push_back(0.06);
  pairs.rows[5] = {{0}, {1}};
  program.rows_changed({5});
  ASSERT_TRUE(program.evaluate_row_values());
  detail::TrajectoryProgram again(d);
  ASSERT_TRUE(again.set_point(at.data()));
  ASSERT_TRUE(again.evaluate_rows());
  ASSERT_EQ(program.row_values().size(), again.row_values().size());
  EXPECT_LT((program.row_values() - again.row_values()).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(LinkSpheres, CoverTheCapsuleWithinTheOvershootAndBoundItsSeparationFromBelow) {
  // Every point of a capsule lies in one of its covering spheres (sampled on the capsule's
  // surface, where it is hardest), and the spheres reach at most kSphereOvershoot beyond it.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& [length, rho] : {std::pair{0.2, 0.02}, {0.45, 0.05}, {0.03, 0.0}, {1.0, 0.1}}) {
    const LinkSpheres s = link_spheres(length, rho);
    EXPECT_LE(s.radius, rho + kSphereOvershoot + 1e-15);
    EXPECT_GE(s.radius, rho);
    for (int trial = 0; trial < 2000; ++trial) {
      // A surface point: on the cylinder at height z in [0, L] or on an end cap.
      const double z = -rho + (length + 2 * rho) * u(rng), phi = 2 * M_PI * u(rng);
      const double along = std::clamp(z, 0.0, length), r = std::sqrt(std::max(0.0, rho * rho - (z - along) * (z - along)));
      const Eigen::Vector3d p(r * std::cos(phi), r * std::sin(phi), z);
      double nearest = 1e9;
      for (int j = 0; j < s.count; ++j) {
        const double c = s.count > 1 ? length * j / (s.count - 1) : 0.0;
        nearest = std::min(nearest, (p - Eigen::Vector3d(0, 0, c)).norm());
      }
      EXPECT_LE(nearest, s.radius + 1e-12) << length << " " << rho << " at " << p.transpose();
    }
  }
  // In the checker: a link over a box face, parallel to it. Each sphere's separation is the
  // analytic one (the height of its centre above the face less its radius); the least of them
  // is within the overshoot below the capsule's.
  const Scene scene = arm_scene("[{type: box, size: [2.0, 2.0, 0.2], xyz: [0.0, 0.0, 0.5]}]");
  CollisionChecker checker(scene);
  const RobotConfiguration x = hover_configuration({0.0, 0.0, 1.5}, 0.0, Eigen::Vector2d(0.0, 0.0));
  const std::vector<LinkCapsule> capsules = link_capsules(checker.model(), x);
  for (int link = 1; link <= 2; ++link) {
    const LinkCapsule& c = capsules[static_cast<std::size_t>(link - 1)];
    const int count = checker.sphere_count(link);
    const LinkSpheres layout = link_spheres((c.b_W - c.a_W).norm(), c.radius);
    ASSERT_EQ(count, layout.count);
    std::vector<PartObstaclePair> pairs = {{link, 0, false}};
    for (int j = 0; j < count; ++j) pairs.push_back({link, 0, false, -1, j});
    std::vector<ClosestPair> out;
    ASSERT_TRUE(checker.pair_separations(x, pairs, out));
    double least = 1e9;
    for (int j = 0; j < count; ++j) {
      const double f = count > 1 ? static_cast<double>(j) / (count - 1) : 0.0;
      const Eigen::Vector3d centre = (1.0 - f) * c.a_W + f * c.b_W;
      EXPECT_NEAR(out[static_cast<std::size_t>(j) + 1].distance, centre.z() - 0.6 - layout.radius, 1e-8) << link << " " << j;
      least = std::min(least, out[static_cast<std::size_t>(j) + 1].distance);
    }
    EXPECT_LE(least, out[0].distance + 1e-9);
    EXPECT_GE(least, out[0].distance - kSphereOvershoot - 1e-9);
  }
}

TEST(StallWatch, StopsAfterThirtyIterationsWithoutProgressAndKeepsTheBestFeasibleIterate) {
  detail::StallWatch watch;
  const Eigen::VectorXd a = Eigen::Vector2d(1.0, 2.0), b = Eigen::Vector2d(3.0, 4.0);
  EXPECT_TRUE(watch.offer(a, 100.0, 1e-3));  // infeasible: not a candidate, no count yet
  EXPECT_EQ(watch.best().size(), 0);
  EXPECT_TRUE(watch.offer(a, 50.0, 0.0));
  // Circling within 1e-6 of 50, feasible or not, an unknown iterate: 29 more go on.
  for (int i = 1; i < detail::StallWatch::kIterations; ++i)
    EXPECT_TRUE(watch.offer(i % 3 ? b : Eigen::VectorXd(), 50.0 - 1e-5 * (i % 2), i % 4 ? 0.0 : 1.0)) << i;
  EXPECT_FALSE(watch.offer(b, 50.0, 0.0));
  EXPECT_EQ(watch.best(), a);
  EXPECT_EQ(watch.best_objective(), 50.0);
  // Progress resets the count.
  detail::StallWatch progressing;
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(progressing.offer(b, 100.0 - i, 0.0));
  EXPECT_EQ(progressing.best_objective(), 1.0);
}

TEST(SmoothMinimum, IsWithinItsBoundsOfTheLeastMarginAndItsGradientIsExact) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double s = 0.003;
  for (int trial = 0; trial < 50; ++trial) {
    // Margins that are smooth functions of 3 parameters z: m_i(z) = a_i + b_i . z + c_i |z|^2.
    const int n = 1 + trial % 8;
    Eigen::VectorXd a(n);
    Eigen::MatrixXd b(n, 3);
    Eigen::VectorXd c(n);
    for (int i = 0; i < n; ++i) {
      a[i] = 0.01 * u(rng);  // within a few s of each other: the smoothing matters
      c[i] = u(rng);
      for (int j = 0; j < 3; ++j) b(i, j) = u(rng);
    }
    const Eigen::Vector3d z0(0.001 * u(rng), 0.001 * u(rng), 0.001 * u(rng));
    auto margins = [&](const Eigen::Vector3d& z, Eigen::MatrixXd* d) {
      if (d) {
        d->resize(n, 3);
        for (int i = 0; i < n; ++i) d->row(i) = b.row(i) + 2.0 * c[i] * z.transpose();
      }
      return Eigen::VectorXd(a + b * z + c * z.squaredNorm());
    };
    std::vector<int> members(static_cast<std::size_t>(n));
    std::iota(members.begin(), members.end(), 0);
    Eigen::MatrixXd d;
    const Eigen::VectorXd m0 = margins(z0, &d);
    Eigen::RowVectorXd gradient;
    const double value = detail::smooth_minimum(m0, d, members, s, gradient);
    EXPECT_LE(value, m0.minCoeff() + 1e-15);
    EXPECT_GE(value, m0.minCoeff() - s * std::log(static_cast<double>(n)) - 1e-15);
    // Independently: -s log(sum exp(-m_i / s)) by central differences.
    auto direct = [&](const Eigen::Vector3d& z) {
      const Eigen::VectorXd m = margins(z, nullptr);
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += std::exp(-m[i] / s);
      return -s * std::log(sum);
    };
    EXPECT_NEAR(value, direct(z0), 1e-12);
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d h = 1e-6 * Eigen::Vector3d::Unit(j);
      EXPECT_NEAR(gradient[j], (direct(z0 + h) - direct(z0 - h)) / 2e-6, 1e-6) << trial << " " << j;
    }
  }
  // One member: the margin itself.
  Eigen::RowVectorXd gradient;
  EXPECT_EQ(detail::smooth_minimum(Eigen::Vector2d(0.2, 0.1), Eigen::Matrix2d::Identity(), {1}, 0.003, gradient), 0.1);
  EXPECT_EQ(gradient, Eigen::RowVector2d(0.0, 1.0));
}

}  // namespace
}  // namespace amflat
