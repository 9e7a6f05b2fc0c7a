// plan with the clearance of the real motion in the optimizer (PlanOptions::motion_clearance),
// on scenes of the failure classes of blanket conservatism (tests/data/motion_clearance): a via
// point closer to a box than the tilt allowance, a via point passed fast, an arm whose start
// and goal agree, and a window that only a folded arm passes. Each against the default plan,
// with the trajectory re-checked here: the flatness map at the via knots, and the clearance of
// every part at 2 ms through the checker's broad-phase closest-pair query (not the rows'
// pair separations).
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace amflat {
namespace {

Scene failure_scene(const std::string& name) {
  return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/tests/data/motion_clearance/" + name + ".yaml");
}

PlanOptions options(bool motion_clearance) {
  PlanOptions o;
  o.track = false;
  o.motion_clearance = motion_clearance;
  return o;
}

// The smallest obstacle distance of the real motion at 2 ms (-1 where it is in collision).
double dense_clearance(const Scene& scene, const PolynomialFlatTrajectory& trajectory) {
  CollisionChecker checker(scene);
  Model model = make_model(scene);
  double closest = 1e9;
  for (double t = 0.0; t <= trajectory.end_time(); t += 2e-3) {
    set_payload_mass(model, trajectory.payload_at(t));
    const FlatnessMap m = flatness_map(model, trajectory.at(t));
    const RobotConfiguration x{m.p_WB, m.R_WB, m.q};
    closest = std::min(closest, checker.in_collision(x) ? -1.0 : checker.closest_obstacle(x).distance);
  }
  return closest;
}

// The base origin and speed where the trajectory passes task.via[0] (its knot).
std::pair<Eigen::Vector3d, double> at_via(const Scene& scene, const PlanResult& r) {
  for (std::size_t i = 0; i < r.knots.size(); ++i) {
    if (!r.knots[i].exact || i == 0 || i + 1 == r.knots.size()) continue;
    const FlatnessMap m = flatness_map(make_model(scene), r.optimization.trajectory->at(r.optimization.knot_times[i]));
    return {m.p_WB, m.v_W.norm()};
  }
  ADD_FAILURE() << "no via knot";
  return {Eigen::Vector3d::Constant(NAN), 0.0};
}

TEST(MotionClearance, AViaPointCloserToABoxThanTheTiltAllowanceIsPlannedAndReachedExactly) {
  const Scene scene = failure_scene("via_beside_box");
  // The default plan refuses it as bad input: 0.2 m apart, less than 0.05 + 0.157 m.
  EXPECT_THROW(plan_trajectory(scene, options(false)), TaskPointError);
  const PlanResult r = plan_trajectory(scene, options(true));
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  const auto [p, speed] = at_via(scene, r);
  EXPECT_LT((p - scene.task.via[0].xyz_W).norm(), 1e-6);
  EXPECT_GT(speed, 0.5);  // passed moving, beside the box
  EXPECT_GT(dense_clearance(scene, *r.optimization.trajectory), scene.world.clearance - 1e-3);
}

TEST(MotionClearance, AViaPointBesideATurnedBoxIsPlannedByDefaultAndReachedExactly) {
  const Scene scene = failure_scene("via_beside_turned_box");
  EXPECT_THROW(plan_trajectory(scene, options(false)), TaskPointError);
  PlanOptions defaults;
  defaults.track = false;
  const PlanResult r = plan_trajectory(scene, defaults);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  const auto [p, speed] = at_via(scene, r);
  EXPECT_LT((p - scene.task.via[0].xyz_W).norm(), 1e-6);
  EXPECT_GT(speed, 0.5);
  EXPECT_GT(dense_clearance(scene, *r.optimization.trajectory), scene.world.clearance - 1e-3);
}

TEST(MotionClearance, AWindowPassedByABoxBaseIsPlannedByDefault) {
  const Scene scene = failure_scene("window_box_base");
  PlanOptions allowance = options(false);
  allowance.planner.time_limit = 1.0;
  EXPECT_EQ(plan_trajectory(scene, allowance).stage, "waypoints");
  PlanOptions defaults;
  defaults.track = false;
  const PlanResult r = plan_trajectory(scene, defaults);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_GT(dense_clearance(scene, *r.optimization.trajectory), scene.world.clearance - 1e-3);
  EXPECT_TRUE(r.audit->collision_free);
}

TEST(MotionClearance, AViaPointPassedAtMoreThanTwoMetresPerSecondIsReachedExactly) {
  const Scene scene = failure_scene("fast_via");
  const PlanResult r = plan_trajectory(scene, options(true));
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  const auto [p, speed] = at_via(scene, r);
  EXPECT_LT((p - scene.task.via[0].xyz_W).norm(), 1e-6);
  EXPECT_GT(speed, 2.0);
  EXPECT_GT(dense_clearance(scene, *r.optimization.trajectory), scene.world.clearance - 1e-3);
}

// The largest departure of each joint from its start value along the trajectory.
Eigen::VectorXd joint_travel(const Scene& scene, const PlanResult& r) {
  const Model model = make_model(scene);
  Eigen::VectorXd worst = Eigen::VectorXd::Zero(scene.robot.dof());
  const PolynomialFlatTrajectory& trajectory = *r.optimization.trajectory;
  for (double t = 0.0; t <= trajectory.end_time(); t += 2e-3)
    worst = worst.cwiseMax((trajectory.at(t).eta[0] - scene.task.start.q).cwiseAbs());
  return worst;
}

TEST(MotionClearance, AJointWhoseStartAndGoalAgreeStaysPut) {
  const Scene scene = failure_scene("joint_agree");
  const PlanResult fixed = plan_trajectory(scene, options(false));
  const PlanResult shaped = plan_trajectory(scene, options(true));
  ASSERT_TRUE(fixed.feasible) << fixed.stage << ": " << fixed.failure;
  ASSERT_TRUE(shaped.feasible) << shaped.stage << ": " << shaped.failure;
  const Eigen::VectorXd before = joint_travel(scene, fixed), after = joint_travel(scene, shaped);
  EXPECT_GT(before.maxCoeff(), 0.1);  // the sampling planner's wander survives the fixed knots
  EXPECT_LT(after.maxCoeff(), 0.02) << "joint travel " << after.transpose();
  EXPECT_LE(shaped.optimization.duration, fixed.optimization.duration * (1.0 + 1e-6));
  EXPECT_GT(dense_clearance(scene, *shaped.optimization.trajectory), scene.world.clearance - 1e-3);
}

TEST(MotionClearance, ATightWindowHasAPathAtHoverClearanceWhereTheTiltAllowanceLeavesNone) {
  const Scene scene = failure_scene("window_tight");
  PlanOptions fixed = options(false);
  fixed.planner.time_limit = 1.0;
  const PlanResult refused = plan_trajectory(scene, fixed);
  EXPECT_FALSE(refused.feasible);
  EXPECT_EQ(refused.stage, "waypoints");
  // At world.clearance alone the planner finds the passage, the arm folded in the window.
  PlannerOptions planner;
  planner.clearance_allowance = 0.0;
  planner.time_limit = 5.0;
  const WaypointPlan path = plan_waypoints(scene, planner);
  ASSERT_TRUE(path.solved) << path.failure;
  // Where the straight motion between two waypoints crosses the wall's plane x = 2.
  double folded = -1.0;
  for (std::size_t i = 0; i + 1 < path.waypoints.size(); ++i) {
    const Waypoint &a = path.waypoints[i], &b = path.waypoints[i + 1];
    if ((a.p_WB.x() - 2.0) * (b.p_WB.x() - 2.0) > 0.0 || a.p_WB.x() == b.p_WB.x()) continue;
    const double s = (2.0 - a.p_WB.x()) / (b.p_WB.x() - a.p_WB.x());
    folded = std::max(folded, std::abs(a.q[0] + s * (b.q[0] - a.q[0]) + M_PI / 2));  // either way
  }
  EXPECT_GT(folded, 0.8) << "the arm hangs (q1 = -pi/2) through the window";

  // The whole plan: feasible, clear of the wall on the dense motion (checked here); while the
  // base overlaps the wall's thickness (within its radius of it) the tilt stays below 0.3 rad,
  // and while its centre is inside the wall the arm is folded: its lowest point at most 0.3 m
  // below the base origin (hanging, q1 = -pi/2, it reaches 0.45 m below: through the sill).
  const PlanResult r = plan_trajectory(scene, options(true));
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_GT(dense_clearance(scene, *r.optimization.trajectory), scene.world.clearance - 1e-3);
  const Model model = make_model(scene);
  double worst_tilt = 0.0, deepest = -1e9;
  int in_window = 0;
  for (double t = 0.0; t <= r.optimization.trajectory->end_time(); t += 1e-3) {
    const FlatnessMap m = flatness_map(model, r.optimization.trajectory->at(t));
    if (std::abs(m.p_WB.x() - 2.0) > 0.1 + 0.3) continue;
    ++in_window;
    worst_tilt = std::max(worst_tilt, std::acos(std::clamp(m.R_WB(2, 2), -1.0, 1.0)));
    if (std::abs(m.p_WB.x() - 2.0) > 0.1) continue;
    for (const LinkCapsule& c : link_capsules(model, {m.p_WB, m.R_WB, m.q}))
      deepest = std::max(deepest, m.p_WB.z() - std::min(c.a_W.z(), c.b_W.z()) + c.radius);
  }
  ASSERT_GT(in_window, 10);
  EXPECT_LT(worst_tilt, 0.3);
  EXPECT_LT(deepest, 0.3) << "the arm hangs in the window";
}

TEST(MotionClearance, AFailedAttemptFallsBackToTheTiltAllowanceAndSaysWhy) {
  // arm3_nonplanar with seed 3: the planner's path at hover clearance starts the shaped
  // problem far from feasible (the via point is passed moving where the path turns back, and
  // the start loops 1 m beyond the world's y bound), and its first solve cannot lower the
  // violation; the tilt allowance's plan of the same scene is feasible, and is the result,
  // with the first attempt's failure named. Neither another Hessian nor Ipopt is tried on
  // that start (Ipopt spent its 10 s limit there).
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/arm3_nonplanar.yaml");
  PlanOptions o;
  o.track = false;
  o.planner.seed = 3;
  std::vector<std::string> stages;
  o.progress = [&](const std::string& stage) { stages.push_back(stage); };
  const PlanResult r = plan_trajectory(scene, o);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_EQ(std::count(stages.begin(), stages.end(), "fallback"), 1);
  EXPECT_EQ(std::count(stages.begin(), stages.end(), "waypoints"), 2);  // each attempt plans its own
  EXPECT_EQ(r.fallback.rfind("motion clearance: optimization: ", 0), 0u) << r.fallback;
  EXPECT_NE(r.fallback.find("planned with the tilt allowance instead"), std::string::npos) << r.fallback;
  EXPECT_NE(r.fallback.find("(SQP: "), std::string::npos) << r.fallback;
  EXPECT_NE(r.fallback.find("SQP_Locally_Infeasible"), std::string::npos) << r.fallback;
  EXPECT_EQ(r.fallback.find("Ipopt"), std::string::npos) << r.fallback;
  // The stages' times are the fallback's; the failed attempt's is first_attempt, within the
  // total with them.
  const StageTimes& t = r.times;
  EXPECT_GT(t.first_attempt, 0.0);
  EXPECT_GE(t.total, t.first_attempt + t.waypoints + t.optimization + t.refinement + t.audit);
  // The same as asking for the tilt allowance outright.
  o.motion_clearance = false;
  const PlanResult direct = plan_trajectory(scene, o);
  ASSERT_TRUE(direct.feasible);
  EXPECT_TRUE(direct.fallback.empty());
  EXPECT_EQ(direct.times.first_attempt, 0.0);
  EXPECT_EQ(r.optimization.duration, direct.optimization.duration);
}

// The SQP's structured Hessian (the objective's exact one plus the rows' curvature) against
// BFGS from the identity on the same plans: the same verdict and nearly the same trajectory,
// in fewer iterations over the scenes (a wrong objective Hessian would cost iterations).
TEST(MotionClearance, TheStructuredHessianPlansTheSameTrajectoriesInFewerIterations) {
  int structured_iterations = 0, bfgs_iterations = 0;
  for (const std::string name : {"fast_via", "joint_agree", "via_beside_box", "window_box_base"}) {
    const Scene scene = failure_scene(name);
    PlanOptions structured = options(true), bfgs = options(true);
    bfgs.optimizer.structured_hessian = false;
    const PlanResult a = plan_trajectory(scene, structured), b = plan_trajectory(scene, bfgs);
    ASSERT_TRUE(a.feasible) << name << ": " << a.failure;
    ASSERT_TRUE(b.feasible) << name << ": " << b.failure;
    EXPECT_TRUE(a.fallback.empty() && b.fallback.empty()) << name;
    EXPECT_NEAR(a.optimization.duration, b.optimization.duration, 0.01 * b.optimization.duration) << name;
    EXPECT_NEAR(a.optimization.cost, b.optimization.cost, 0.01 * b.optimization.cost) << name;
    structured_iterations += a.optimization_iterations;
    bfgs_iterations += b.optimization_iterations;
  }
  EXPECT_LT(structured_iterations, bfgs_iterations);
}

TEST(PlanProgress, NamesEachStageAsItStartsAndTheFallback) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  std::vector<std::string> stages;
  PlanOptions o;
  o.progress = [&](const std::string& stage) { stages.push_back(stage); };
  ASSERT_TRUE(plan_trajectory(scene, o).feasible);
  EXPECT_EQ(stages,
            (std::vector<std::string>{"waypoints", "optimization", "refinement", "audit", "tracking", "robustness"}));
  stages.clear();
  o.track = false;
  ASSERT_TRUE(plan_trajectory(scene, o).feasible);
  EXPECT_EQ(stages, (std::vector<std::string>{"waypoints", "optimization", "refinement", "audit"}));
}

}  // namespace
}  // namespace amflat
