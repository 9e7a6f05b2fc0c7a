// The whole pipeline (plan_trajectory) on degenerate tasks: a task that does not move, via
// points that coincide, a leg of zero length with a payload change, a goal one turn of yaw
// away, and a k = 0 robot whose planner path winds the long way round. Each must give a
// correct plan (asserted on the sampled trajectory, not on the verdict alone).
#include "amflat/model/hover.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "plan_detail.hpp"  // src/plan: where a time lies in the plan

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace amflat {
namespace {

std::string shipped_text(const std::string& name) {
  std::ifstream in(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A shipped scene with its task block (from `task:` up to the `expect:` line) replaced.
Scene with_task(const std::string& name, const std::string& task) {
  std::string text = shipped_text(name);
  const auto from = text.find("\ntask:"), to = text.find("\nexpect:");
  EXPECT_NE(from, std::string::npos);
  EXPECT_NE(to, std::string::npos);
  text.replace(from + 1, to - from - 1, task + "\n");
  return parse_scene(text, name + " (edited task)");
}

PlanResult plan(const Scene& scene) {
  PlanOptions options;
  options.track = false;  // the tracker has its own tests; here the plan itself is checked
  return plan_trajectory(scene, options);
}

double yaw_travel(const std::vector<TrajectorySample>& samples) {
  double travel = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i)
    travel += std::abs(std::remainder(samples[i].rpy.z() - samples[i - 1].rpy.z(), 2.0 * M_PI));
  return travel;
}

double max_distance_from(const std::vector<TrajectorySample>& samples, const Eigen::Vector3d& p_W) {
  double d = 0.0;
  for (const TrajectorySample& s : samples) d = std::max(d, (s.p_WB - p_W).norm());
  return d;
}

TEST(PlanEdgeCases, GoalAtTheStartIsAShortHoverThatDoesNotMove) {
  const Scene scene = with_task("paper_delivery.yaml",
                                "task:\n  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}\n"
                                "  goal: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}");
  const PlanResult r = plan(scene);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  ASSERT_FALSE(r.samples.empty());
  EXPECT_GT(r.samples.back().t, 0.0);
  EXPECT_LE(r.samples.back().t, 1.0);
  EXPECT_LT(max_distance_from(r.samples, Eigen::Vector3d(0, 0, 1)), 1e-9);
  for (const TrajectorySample& s : r.samples) {
    EXPECT_LT(s.rpy.norm(), 1e-9) << s.t;
    EXPECT_LT((s.q - Eigen::Vector2d(-1.2, 0.6)).norm(), 1e-9) << s.t;
  }
}

TEST(PlanEdgeCases, GoalOneTurnOfYawAwayIsTheStartOrientationAndIsNotTurnedTo) {
  const Scene scene = with_task("quad_k0.yaml",
                                "task:\n  start: {xyz: [0, 0, 1.0], yaw: 0.0}\n"
                                "  goal: {xyz: [0, 0, 1.0], yaw: 6.283185307179586}");
  const PlanResult r = plan(scene);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_LT(yaw_travel(r.samples), 1e-6);
  EXPECT_LT(max_distance_from(r.samples, Eigen::Vector3d(0, 0, 1)), 1e-9);
}

// Two via points at the same place: the parcel is picked up at the first and the second adds
// no motion. The robot rests at the via point while the payload changes.
TEST(PlanEdgeCases, CoincidentViaPointsGiveOneRestWithThePayloadChange) {
  const Scene scene = with_task("paper_delivery.yaml",
                                "task:\n  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}\n  via:\n"
                                "    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}\n"
                                "    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2]}\n"
                                "  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6]}");
  const PlanResult r = plan(scene);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  int changes = 0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    if (r.samples[i].payload == r.samples[i - 1].payload) continue;
    ++changes;
    EXPECT_EQ(r.samples[i].payload, 0.5);
    // The first sample with the payload is up to one audit step (1 ms) after the rest, where
    // the motion starts as t^5 (the rest's derivatives vanish to the 4th).
    EXPECT_LT((r.samples[i].p_WB - Eigen::Vector3d(1, 1, 1.5)).norm(), 1e-9);
    EXPECT_LT(r.samples[i].v_W.norm(), 1e-6);
  }
  EXPECT_EQ(changes, 1);
  EXPECT_LT((r.samples.back().p_WB - Eigen::Vector3d(3, 3, 1.2)).norm(), 1e-9);
}

// A via point at the start with a pick-up: a leg of zero length. The pick-up happens at the
// start position, at rest, before the robot moves.
TEST(PlanEdgeCases, APickUpAtTheStartIsALegOfZeroLength) {
  const Scene scene = with_task("paper_delivery.yaml",
                                "task:\n  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}\n  via:\n"
                                "    - {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6], payload: 0.5}\n"
                                "  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6]}");
  const PlanResult r = plan(scene);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  double pick_up = -1.0;
  for (const TrajectorySample& s : r.samples)
    if (s.payload == 0.5) {
      pick_up = s.t;
      EXPECT_LT((s.p_WB - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
      break;
    } else {
      EXPECT_LT((s.p_WB - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9) << "moved before the pick-up, t = " << s.t;
    }
  EXPECT_GE(pick_up, 0.0);
  EXPECT_LE(pick_up, 1.0);
  EXPECT_EQ(r.samples.back().payload, 0.5);
}

// quad_k0: the planner's path reaches the pick-up (yaw pi/2) turning 3 pi/2 clockwise. The
// plan turns the short way on both legs: pi/2 there, pi/2 back, with the overshoot of the
// yaw polynomial between its moving knots (0.15 rad measured); the long way is 2 pi.
TEST(PlanEdgeCases, ABoxShapedQuadrotorTurnsTheShortWayOnEachLeg) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/quad_k0.yaml");
  const PlanResult r = plan(scene);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  EXPECT_LT(yaw_travel(r.samples), 1.25 * M_PI);
}

// Joint rates of 2 mrad/s would need legs of several minutes: the optimizer slows down to
// its longest segment and the verdict names both the rate and that cap.
TEST(PlanEdgeCases, LimitsThatNeedSlowerThanTheLongestSegmentAreNamed) {
  std::string text = shipped_text("paper_delivery.yaml");
  for (std::size_t at; (at = text.find("dq: 4.0")) != std::string::npos;) text.replace(at, 7, "dq: 0.002");
  const PlanResult r = plan(parse_scene(text, "paper_delivery.yaml (slow joints)"));
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.stage, "optimization");
  EXPECT_EQ(r.failure.rfind("dq1: reaches", 0), 0u) << r.failure;  // named as report.json names it
  EXPECT_NE(r.failure.find("longest allowed duration (120 s)"), std::string::npos) << r.failure;
  // Where, and the solver's verdict (the SQP's: its first solve found the violation cannot be
  // lowered, so Ipopt is not tried).
  EXPECT_NE(r.failure.find(" on leg 1 (task.start to task.via[0]) (SQP: SQP_Locally_Infeasible)"), std::string::npos)
      << r.failure;
}

// Task points on a joint's stop (the loader accepts a limit itself): the start, the via point
// and the goal each with a joint at +-2.8 rad, its limit. Every bound used to be pulled in by
// 1e-4 of its range at every point, the task point's own included, so that these failed
// after Ipopt's restoration; they plan, and the trajectory keeps the stop.
TEST(PlanEdgeCases, TaskPointsOnAJointsStopArePlanned) {
  const std::string start = "  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}";
  const std::string via = "    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}";
  const std::string goal = "  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6]}";
  const std::string task_text = "task:\n  payload: 0.0\n" + start + "\n  via:\n" + via + "\n" + goal;
  const std::vector<std::pair<std::string, std::string>> edits = {
      {goal, "  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 2.8]}"},
      {start, "  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-2.8, 0.6]}"},
      {via, "    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, -2.8], payload: 0.5}"}};
  for (const auto& [from, to] : edits) {
    std::string task = task_text;
    task.replace(task.find(from), from.size(), to);
    const PlanResult r = plan(with_task("paper_delivery.yaml", task));
    SCOPED_TRACE(to);
    ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
    double q1_min = 0.0, q2_min = 0.0, q2_max = 0.0;
    for (const TrajectorySample& sample : r.samples) {
      q1_min = std::min(q1_min, sample.q[0]);
      q2_min = std::min(q2_min, sample.q[1]);
      q2_max = std::max(q2_max, sample.q[1]);
    }
    EXPECT_GE(q1_min, -2.8);
    EXPECT_GE(q2_min, -2.8);
    EXPECT_LE(q2_max, 2.8);
    EXPECT_NEAR(std::max({-q1_min, -q2_min, q2_max}), 2.8, 1e-6);  // the stop, at the sample nearest the task point
  }
}

// A hover need just beyond its bound is printed with the digits that tell them apart (it read
// "needs 3.27 N m, beyond 3.27 N m"), and a lower bound the reserve raises says so (it read
// "the limit 0 N less the reserve").
TEST(PlanEdgeCases, HoverFailuresTellTheNumbersApartAndSayHowTheReserveMovesTheBound) {
  std::string text = shipped_text("paper_delivery.yaml");
  for (std::size_t at; (at = text.find("tau: 6.0")) != std::string::npos;) text.replace(at, 8, "tau: 3.63285");
  const PlanResult near = plan(parse_scene(text, "paper_delivery.yaml (joint torques at the hover's need)"));
  ASSERT_EQ(near.stage, "hover");
  EXPECT_NE(near.failure.find("tau1: hovering at task.via[0] (payload 0.5 kg) needs 3.2702 N m, beyond 3.2696 N m "
                              "(the limit +-3.633 N m less the actuator reserve"),
            std::string::npos)
      << near.failure;
  std::string strong = shipped_text("paper_delivery.yaml");
  strong.replace(strong.find("thrust: [2.0, 80.0]"), 19, "thrust: [0.0, 800.0]");
  const PlanResult over = plan(parse_scene(strong, "paper_delivery.yaml (a tenfold thrust range)"));
  ASSERT_EQ(over.stage, "hover");
  EXPECT_NE(over.failure.find("needs 31.39 N, below 80 N (the limit 0 N raised by the actuator reserve of 10 %"),
            std::string::npos)
      << over.failure;
}

// A verdict's place: task points, legs, and the goal's hover after a payload change there
// (a via point at the goal: the goal's knot, then a copy carrying the new payload, as
// knots_from_waypoints makes them): both are "at task.goal". Before,
// the goal's own knot, no longer the last, was named by its leg: "at task.via[0]".
TEST(PlanEdgeCases, AVerdictsPlaceNamesTheGoalAlsoWhenThePayloadChangesThere) {
  // One via point; the goal's grasp as a via point at the goal (a hover knot after it).
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  auto knot = [](double x, int leg, double payload) {
    TrajectoryKnot k;
    k.p_WB = Eigen::Vector3d(x, 0.0, 1.0);
    k.q = Eigen::Vector2d(-1.2, 0.6);
    k.leg = leg;
    k.exact = true;
    k.payload = payload;
    return k;
  };
  // As knots_from_waypoints makes them: the goal's knot starts no leg (leg 1 of 2), its copy
  // after the grasp hovers there.
  const std::vector<TrajectoryKnot> knots = {knot(0.0, 0, 0.0), knot(1.0, 1, 0.0), knot(3.0, 1, 0.0), knot(3.0, 1, 0.5)};
  const std::vector<double> times = {0.0, 2.0, 5.0, 6.0};
  using plan_detail::place_in_plan;
  EXPECT_EQ(place_in_plan(scene, knots, times, 0.0), "at task.start");
  EXPECT_EQ(place_in_plan(scene, knots, times, 1.0), "on leg 1 (task.start to task.via[0])");
  EXPECT_EQ(place_in_plan(scene, knots, times, 2.0), "at task.via[0]");
  EXPECT_EQ(place_in_plan(scene, knots, times, 3.5), "on leg 2 (task.via[0] to task.goal)");
  EXPECT_EQ(place_in_plan(scene, knots, times, 5.0), "at task.goal");
  EXPECT_EQ(place_in_plan(scene, knots, times, 5.5), "at task.goal");
  EXPECT_EQ(place_in_plan(scene, knots, times, 6.0), "at task.goal");
}

// A release at a via point whose arriving hover (still carrying the parcel) needs a joint
// torque within 1e-4 of its reserved bound: the arriving side of the task point keeps the
// bound itself. Only the leaving side (the lighter robot) was looked at, and the plan failed.
TEST(PlanEdgeCases, AReleaseWhoseArrivingHoverIsAtATorqueBoundIsPlanned) {
  const std::string task =
      "task:\n  payload: 0.5\n  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}\n  via:\n"
      "    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.0}\n"
      "  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6]}";
  Scene scene = with_task("paper_delivery.yaml", task);
  Model model = make_model(scene);
  set_payload_mass(model, 0.5);
  const double arriving = std::abs(static_hover_input(model, scene.task.via[0].q).tau_joints[0]);
  set_payload_mass(model, 0.0);
  const double leaving = std::abs(static_hover_input(model, scene.task.via[0].q).tau_joints[0]);
  set_payload_mass(model, 0.5);
  const double at_start = std::abs(static_hover_input(model, scene.task.start.q).tau_joints[0]);
  ASSERT_GT(arriving, 1.2 * std::max(leaving, at_start));  // the arriving hover alone is at the bound
  // The reserved bound (10 % actuator reserve) 3e-5 of itself above the need: inside the inset.
  scene.robot.arm.links[0].limits.tau_max = arriving * (1.0 + 3e-5) / 0.9;
  const PlanResult r = plan(scene);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  double peak = 0.0;
  for (const TrajectorySample& sample : r.samples) peak = std::max(peak, std::abs(sample.tau_joints[0]));
  EXPECT_LE(peak, arriving * (1.0 + 3e-5) * (1.0 + 1e-9));
  EXPECT_GE(peak, arriving * (1.0 - 1e-6));  // the hover there is reached
}

}  // namespace
}  // namespace amflat
