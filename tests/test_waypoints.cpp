// Waypoint planning (OMPL) with whole-body collision checks (FCL).
#include "amflat/model/hover.hpp"
#include "amflat/planning/waypoint_planner.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace amflat {
namespace {

// A wall at x = 1 with a window 0.7 m tall (z 0.7 .. 1.4) and 1.2 m wide; the base (a 0.2 m
// cylinder) fits through it, the 2-link arm hanging 0.55 m under the base does not: it must
// fold (q1 from -1.5 to within 0.32 rad of 0 or pi, the arm then nearly along x_B). `joint_range` narrows the
// joint limits around the hanging pose (0: the full range).
Scene window_scene(double joint_range = 0.0) {
  const std::string q1 = joint_range > 0 ? "[" + std::to_string(-1.5 - joint_range) + ", " +
                                               std::to_string(-1.5 + joint_range) + "]"
                                         : "[-2.8, 2.8]";
  const std::string q2 = joint_range > 0 ? "[" + std::to_string(-joint_range) + ", " + std::to_string(joint_range) + "]"
                                         : "[-2.8, 2.8]";
  return parse_scene(R"(
name: window
robot:
  base: {mass: 2.0, inertia: [0.02, 0.02, 0.04], collision: {type: cylinder, radius: 0.2, length: 0.1}}
  limits: {thrust: [2, 60], tilt_max: 0.3, base_torque: [4, 4, 2]}
  arm:
    mount: {xyz: [0, 0, -0.1], rpy: [1.5707963267948966, 0, 0]}
    links:
      - {dh: {a: 0.25}, mass: 0.2, com: [-0.125, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: )" + q1 + R"(, dq: 4, tau: 6}}
      - {dh: {a: 0.2}, mass: 0.2, com: [-0.1, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: )" + q2 + R"(, dq: 4, tau: 6}}
world:
  bounds: {min: [-1, -2, 0.5], max: [3, 2, 2]}
  clearance: 0.03
  obstacles:
    - {type: box, size: [0.1, 5, 0.7], xyz: [1, 0, 0.35]}     # below the window: z 0 .. 0.7
    - {type: box, size: [0.1, 5, 1.6], xyz: [1, 0, 2.2]}      # above: z 1.4 .. 3
    - {type: box, size: [0.1, 1.9, 0.7], xyz: [1, 1.55, 1.05]}   # left: y 0.6 .. 2.5
    - {type: box, size: [0.1, 1.9, 0.7], xyz: [1, -1.55, 1.05]}  # right: y -2.5 .. -0.6
task:
  start: {xyz: [0, 0, 1.05], yaw: 0, q: [-1.5, 0]}
  goal: {xyz: [2, 0, 1.05], yaw: 0, q: [-1.5, 0]}
)",
                     "<window>");
}

// Linear interpolation in (base, yaw, joints) between consecutive waypoints, every 1 cm of
// base motion and 0.01 rad of yaw or joint motion: the motion the planner's validity
// checks cover.
std::vector<RobotConfiguration> fine_motion(const std::vector<Waypoint>& w) {
  std::vector<RobotConfiguration> states;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const double span = std::max({(w[i + 1].p_WB - w[i].p_WB).norm() / 0.01, std::abs(w[i + 1].yaw - w[i].yaw) / 0.01,
                                  (w[i + 1].q - w[i].q).cwiseAbs().maxCoeff() / 0.01});
    const int steps = std::max(1, static_cast<int>(std::ceil(span)));
    for (int s = 0; s <= steps; ++s) {
      const double u = static_cast<double>(s) / steps;
      states.push_back(hover_configuration(w[i].p_WB + u * (w[i + 1].p_WB - w[i].p_WB),
                                           w[i].yaw + u * (w[i + 1].yaw - w[i].yaw), w[i].q + u * (w[i + 1].q - w[i].q)));
    }
  }
  return states;
}

TEST(Waypoints, TheWindowIsPassedWithTheArmFoldedAndClearAtOneCentimetre) {
  const Scene scene = window_scene();
  PlannerOptions options;
  options.time_limit = 10.0;
  const WaypointPlan plan = plan_waypoints(scene, options);
  ASSERT_TRUE(plan.solved) << plan.failure;
  ASSERT_GE(plan.waypoints.size(), 3u);
  EXPECT_EQ(plan.waypoints.front().p_WB, scene.task.start.xyz_W);
  EXPECT_EQ(plan.waypoints.back().p_WB, scene.task.goal.xyz_W);
  EXPECT_NEAR(plan.required_clearance, 0.03 + 0.2 * std::sin(0.3), 1e-12);

  // An independent check of the whole motion at 1 cm: no contact, the clearance kept.
  CollisionChecker checker(scene);
  double min_distance = INFINITY, max_fold = 0.0;
  const Eigen::VectorXd q_start = scene.task.start.q;
  bool through_window = false;
  for (const RobotConfiguration& x : fine_motion(plan.waypoints)) {
    ASSERT_FALSE(checker.in_collision(x));
    min_distance = std::min(min_distance, checker.closest_obstacle(x).distance);
    max_fold = std::max(max_fold, (x.q - q_start).cwiseAbs().maxCoeff());
    through_window |= std::abs(x.p_WB.x() - 1.0) < 0.05;
  }
  EXPECT_TRUE(through_window);
  EXPECT_GE(min_distance, plan.required_clearance - 1e-3);  // between 1 cm samples: 1e-3 slack
  // The hanging arm reaches z = 1.05 - 0.1 - 0.45 = 0.5 < 0.7: a joint must turn by much.
  EXPECT_GT(max_fold, 0.3);
  EXPECT_NEAR(plan.min_clearance, min_distance, 2e-3);
}

// A 1.5 kg package lifted 3.3 m to a balcony under a deck, by a 2-link arm with a 2 N m
// elbow: hanging straight down (q = [-pi/2, 0]) the elbow carries nothing, with link 2 level
// it would need (0.25 kg x 0.1 m + 1.5 kg x 0.2 m) g = 3.19 N m. Planned on clearance alone,
// the RRT path (seed 1) swings the loaded arm through such poses; the optimizer can only slow
// down and then fails. With the torque bounds every waypoint can be held still.
Scene balcony_scene() {
  return parse_scene(R"(
name: balcony
robot:
  base: {mass: 2.7, inertia: [0.03, 0.03, 0.05], collision: {type: cylinder, radius: 0.3, length: 0.1}}
  limits: {thrust: [2.0, 54.0], tilt_max: 0.5, base_torque: [4.0, 4.0, 2.0]}
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - {dh: {a: 0.2}, mass: 0.25, com: [-0.1, 0, 0], inertia: [1.0e-4, 8.5e-4, 8.5e-4], radius: 0.02,
         limits: {q: [-3.0, 0.0], dq: 3.0, tau: 4.0}}
      - {dh: {a: 0.2}, mass: 0.25, com: [-0.1, 0, 0], inertia: [1.0e-4, 8.5e-4, 8.5e-4], radius: 0.02,
         limits: {q: [-2.6, 2.6], dq: 3.0, tau: 2.0}}
  payload: {offset: [0, 0, 0]}
world:
  bounds: {min: [-1.0, -2.0, 0.9], max: [4.0, 2.0, 5.0]}
  obstacles:
    - {type: box, size: [0.3, 6.0, 5.0], xyz: [4.15, 0.0, 2.5]}
    - {type: box, size: [1.2, 2.0, 0.2], xyz: [3.4, 0.0, 3.4]}
task:
  start: {xyz: [0.0, 0.0, 1.2], yaw: 0.0, q: [-1.5707963, 0.0]}
  via:
    - {xyz: [1.0, 0.0, 1.0], yaw: 0.0, q: [-1.5707963, 0.0], payload: 1.5}
  goal: {xyz: [3.3, 0.0, 4.3], yaw: 0.0, q: [-1.5707963, 0.0]}
)", "balcony");
}

// The largest static elbow torque over the loaded leg's waypoints, N m.
double loaded_elbow_torque(const Scene& scene, const WaypointPlan& plan) {
  Model model = make_model(scene);
  set_payload_mass(model, 1.5);
  double worst = 0.0;
  for (const Waypoint& w : plan.waypoints)
    if (w.leg == 1) worst = std::max(worst, std::abs(static_hover_input(model, w.q).tau_joints[1]));
  return worst;
}

TEST(Waypoints, WithTorqueBoundsEveryWaypointCanBeHeldWithTheLegsPayload) {
  const Scene scene = balcony_scene();
  const WaypointPlan free = plan_waypoints(scene);
  ASSERT_TRUE(free.solved) << free.failure;
  EXPECT_GT(loaded_elbow_torque(scene, free), 1.8);  // the problem this guards against
  PlannerOptions options;
  options.holdable = [](const ControlInput& u, const Eigen::VectorXd&) {
    return (u.tau_B.cwiseAbs().array() <= Eigen::Array3d(3.6, 3.6, 1.8)).all() &&
           (u.tau_joints.cwiseAbs().array() <= Eigen::Array2d(3.6, 1.8)).all();
  };
  const WaypointPlan held = plan_waypoints(scene, options);
  ASSERT_TRUE(held.solved) << held.failure;
  EXPECT_LE(loaded_elbow_torque(scene, held), 1.8);
  Model model = make_model(scene);
  for (const Waypoint& w : held.waypoints) {
    set_payload_mass(model, w.leg == 0 ? 0.0 : 1.5);
    const ControlInput u = static_hover_input(model, w.q);
    EXPECT_LE(std::abs(u.tau_joints[0]), 3.6) << w.leg;
    EXPECT_LE(u.tau_B.cwiseAbs().maxCoeff(), 3.6) << w.leg;
  }
}

TEST(Waypoints, WithTheArmLockedThereIsNoPathAndThePlannerSaysSoInTime) {
  const Scene scene = window_scene(0.01);
  PlannerOptions options;
  options.time_limit = 1.0;
  const WaypointPlan plan = plan_waypoints(scene, options);
  EXPECT_FALSE(plan.solved);
  ASSERT_EQ(plan.legs.size(), 1u);
  EXPECT_FALSE(plan.legs[0].solved);
  EXPECT_NE(plan.failure.find("no collision-free path"), std::string::npos) << plan.failure;
  EXPECT_LT(plan.legs[0].planning_time, options.time_limit + 1.0);
  EXPECT_TRUE(plan.waypoints.empty());
}

TEST(Waypoints, MotionChecksDoNotTunnelThroughAThinWall) {
  // A 1 cm plate across the whole flight volume between start and goal: the motions of the
  // open space around it take long strides (conservative advancement); none may step over it.
  Scene scene = window_scene();
  scene.world.obstacles.clear();
  Obstacle plate;
  plate.shape.type = Shape::Type::Box;
  plate.shape.box_size = Eigen::Vector3d(0.01, 10.0, 10.0);
  plate.placement.xyz = Eigen::Vector3d(1.0, 0.0, 1.0);
  scene.world.obstacles.push_back(plate);
  scene.world.clearance = 0.0;
  PlannerOptions options;
  options.time_limit = 0.5;
  const WaypointPlan plan = plan_waypoints(scene, options);
  EXPECT_FALSE(plan.solved);
}

// Narrow passages of three kinds (a slot between walls the base fits to 1 cm, a window passed
// folded, a window for a square base): over seeds, at a budget where uniform sampling often
// fails, the bridge-test retry solves (nearly) every leg, and its paths are as clear as any.
TEST(Waypoints, TheBridgeTestRetryFindsNarrowPassagesUniformSamplingMisses) {
  const std::string data = std::string(AMFLAT_SOURCE_DIR) + "/tests/data/";
  for (const char* file : {"narrow_passages/slot.yaml", "motion_clearance/window_tight.yaml",
                           "motion_clearance/window_box_base.yaml"}) {
    const Scene scene = load_scene_file(data + file);
    int uniform = 0, retried = 0, bridged = 0;
    for (unsigned seed = 1; seed <= 8; ++seed) {
      PlannerOptions options;
      options.clearance_allowance = 0.0;
      options.iterations = 1000;
      options.seed = seed;
      options.bridge_share = 0.0;
      const WaypointPlan a = plan_waypoints(scene, options);
      uniform += a.solved;
      options.bridge_share = 0.6;
      const WaypointPlan b = plan_waypoints(scene, options);
      // The first attempt is the uniform one, sample for sample: the same verdict.
      if (a.solved) {
        EXPECT_FALSE(b.legs.front().bridge_retry) << file << " seed " << seed;
      }
      retried += b.legs.front().bridge_retry;
      bridged += b.solved;
      if (b.solved) {
        EXPECT_GE(b.min_clearance, scene.world.clearance - 1e-9) << file << " seed " << seed;
      }
    }
    EXPECT_GE(bridged, 7) << file;
    EXPECT_GT(bridged, uniform) << file;  // each scene is chosen where uniform sampling misses
    EXPECT_EQ(retried, 8 - uniform) << file;
  }
}

TEST(Waypoints, SameSeedSamePlan) {
  const Scene scene = window_scene();
  PlannerOptions options;
  options.seed = 7;
  const WaypointPlan a = plan_waypoints(scene, options), b = plan_waypoints(scene, options);
  ASSERT_TRUE(a.solved && b.solved);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
    EXPECT_EQ(a.waypoints[i].p_WB, b.waypoints[i].p_WB);
    EXPECT_EQ(a.waypoints[i].q, b.waypoints[i].q);
  }
}

TEST(Waypoints, EveryPlannerSolvesThePaperScene) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  for (const std::string& name : planner_names()) {
    PlannerOptions options;
    options.planner = name;
    options.time_limit = 1.5;  // the optimizing planners use all of it; margin for a loaded CI machine
    const WaypointPlan plan = plan_waypoints(scene, options);
    EXPECT_TRUE(plan.solved) << name << ": " << plan.failure;
  }
  PlannerOptions bad;
  bad.planner = "nope";
  EXPECT_THROW(plan_waypoints(scene, bad), std::invalid_argument);
}

TEST(Waypoints, InvalidTaskPointsAreNamedWithTheClosestObstacle) {
  Scene scene = window_scene();
  scene.task.goal.xyz_W = {1.0, 0.0, 0.6};  // inside the wall below the window
  try {
    plan_waypoints(scene);
    FAIL() << "expected a TaskPointError";
  } catch (const TaskPointError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("task.goal: "), std::string::npos) << what;
    EXPECT_NE(what.find("obstacle 0 (box"), std::string::npos) << what;
    EXPECT_NE(what.find("in collision"), std::string::npos) << what;
  }
  scene = window_scene();
  scene.task.start.xyz_W = {0.88, 0.0, 1.05};  // clear of the wall, but within the clearance
  try {
    plan_waypoints(scene);
    FAIL() << "expected a TaskPointError";
  } catch (const TaskPointError& e) {
    EXPECT_NE(std::string(e.what()).find("task.start: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("m apart; the plan needs"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace amflat

namespace amflat {
namespace {

Scene shipped(const std::string& name) { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name); }

// scenes/window_fold.yaml (scenes/README.md): the opening is too low for the hanging arm.
TEST(ShippedScenes, WindowFoldPathsAreClearAtOneCentimetreAndFoldTheArm) {
  const Scene scene = shipped("window_fold.yaml");
  for (unsigned seed = 1; seed <= 5; ++seed) {
    PlannerOptions options;
    options.seed = seed;
    const WaypointPlan plan = plan_waypoints(scene, options);
    ASSERT_TRUE(plan.solved) << "seed " << seed << ": " << plan.failure;
    CollisionChecker checker(scene);
    double fold = 0.0, min_distance = INFINITY;
    for (const RobotConfiguration& x : fine_motion(plan.waypoints)) {
      ASSERT_FALSE(checker.in_collision(x)) << "seed " << seed;
      min_distance = std::min(min_distance, checker.closest_obstacle(x).distance);
      fold = std::max(fold, (x.q - scene.task.start.q).cwiseAbs().maxCoeff());
    }
    EXPECT_GE(min_distance, plan.required_clearance - 2e-3) << "seed " << seed;
    EXPECT_GT(fold, 0.5) << "seed " << seed;
  }
}

TEST(ShippedScenes, EverySceneButTheBlockedOnePlans) {
  for (const char* name : {"paper_delivery.yaml", "window_fold.yaml", "shelf_pickup.yaml", "forest.yaml", "corridor.yaml",
                           "open_field.yaml", "quad_k0.yaml", "arm3_nonplanar.yaml"}) {
    const Scene scene = shipped(name);
    const WaypointPlan plan = plan_waypoints(scene);
    EXPECT_TRUE(plan.solved) << name << ": " << plan.failure;
    EXPECT_EQ(plan.legs.size(), scene.task.via.size() + 1) << name;
    EXPECT_GE(plan.min_clearance, plan.required_clearance - 2e-3) << name;
  }
  PlannerOptions quick;
  quick.time_limit = 0.5;
  const WaypointPlan blocked = plan_waypoints(shipped("blocked.yaml"), quick);
  EXPECT_FALSE(blocked.solved);
  EXPECT_NE(blocked.failure.find("no collision-free path"), std::string::npos) << blocked.failure;
}

// The budget is iterations, not the clock: a leg with no path stops after exactly its budget
// with the time cap far away, says so, and a second run ends the same way (a run on the
// clock stops wherever the machine's load has it).
TEST(Waypoints, ALegStopsAtItsIterationBudgetWhateverTheClock) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/blocked.yaml");
  PlannerOptions options;
  options.iterations = 400;
  options.time_limit = 3600.0;
  const WaypointPlan a = plan_waypoints(scene, options), b = plan_waypoints(scene, options);
  ASSERT_FALSE(a.solved);
  ASSERT_EQ(a.legs.size(), 1u);
  EXPECT_EQ(a.legs[0].iterations, 800u);  // the budget, then the bridge-test retry's
  EXPECT_TRUE(a.legs[0].bridge_retry);
  EXPECT_FALSE(a.legs[0].time_capped);
  EXPECT_NE(a.failure.find("no collision-free path found in 400 iterations (and 400 more with bridge-test sampling)"),
            std::string::npos)
      << a.failure;
  EXPECT_EQ(a.failure, b.failure);
  // A time cap that comes first is named as such.
  options.iterations = 100000000;
  options.time_limit = 0.2;
  const WaypointPlan capped = plan_waypoints(scene, options);
  ASSERT_FALSE(capped.solved);
  EXPECT_TRUE(capped.legs[0].time_capped);
  EXPECT_NE(capped.failure.find("before the time cap of 0.2 s"), std::string::npos) << capped.failure;
}

}  // namespace
}  // namespace amflat
