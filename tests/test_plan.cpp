// The pipeline's knot handling (plan/plan.hpp): knots from a waypoint plan, the yaw turned
// the short way, waypoints a straight motion can skip, and the sampled trajectory file.
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

Scene paper_scene() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

Waypoint waypoint(int leg, Eigen::Vector3d p, double yaw, Eigen::VectorXd q) {
  Waypoint w;
  w.leg = leg;
  w.p_WB = p;
  w.yaw = yaw;
  w.q = q;
  return w;
}

// The paper task as a plan: start, a waypoint, the via point (pick-up), a waypoint, the goal.
WaypointPlan paper_plan(const Scene& s) {
  WaypointPlan plan;
  plan.solved = true;
  plan.waypoints = {waypoint(0, s.task.start.xyz_W, 0.0, s.task.start.q),
                    waypoint(0, Eigen::Vector3d(0.5, 0.5, 1.25), 0.25, s.task.start.q),
                    waypoint(0, s.task.via[0].xyz_W, 0.5, s.task.via[0].q),
                    waypoint(1, Eigen::Vector3d(2.0, 2.0, 1.35), 0.75, s.task.goal.q),
                    waypoint(1, s.task.goal.xyz_W, 1.0, s.task.goal.q)};
  return plan;
}

TEST(PlanKnots, TaskPointsAreExactAndThePickUpIsARestWithTheNewPayload) {
  const Scene scene = paper_scene();
  const std::vector<TrajectoryKnot> knots = knots_from_waypoints(scene, paper_plan(scene));
  ASSERT_EQ(knots.size(), 5u);
  const bool rest[5] = {true, false, true, false, true}, exact[5] = {true, false, true, false, true};
  const double payload[5] = {0.0, 0.0, 0.5, 0.5, 0.5};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(knots[i].rest, rest[i]) << i;
    EXPECT_EQ(knots[i].exact, exact[i]) << i;
    EXPECT_EQ(knots[i].payload, payload[i]) << i;
  }
  EXPECT_EQ(knots[3].leg, 1);
}

TEST(PlanKnots, ARepeatedPointMergesAndGoalAtStartIsAHover) {
  const Scene scene = paper_scene();
  WaypointPlan plan = paper_plan(scene);
  plan.waypoints.insert(plan.waypoints.begin() + 3, plan.waypoints[2]);  // leg 1 starting where leg 0 ended
  plan.waypoints[3].leg = 1;
  const std::vector<TrajectoryKnot> knots = knots_from_waypoints(scene, plan);
  EXPECT_EQ(knots.size(), 5u);
  WaypointPlan hover;
  hover.solved = true;
  hover.waypoints = {plan.waypoints.front()};
  const std::vector<TrajectoryKnot> h = knots_from_waypoints(scene, hover);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_TRUE(h[0].rest && h[1].rest);
  // A hover "trajectory" is planned: the optimizer keeps the robot at rest within every limit.
  const OptimizationResult r = optimize_trajectory(scene, h);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_LT(r.trajectory->at(0.5 * r.duration).c[1].norm(), 1e-12);
}

TEST(PlanKnots, WoundYawIsTurnedTheShortWayWhereThatStaysClear) {
  const Scene scene = paper_scene();
  WaypointPlan plan = paper_plan(scene);
  plan.waypoints[1].yaw = -2.5;                  // the planner wandered
  plan.waypoints[2].yaw = 0.5 - 2.0 * M_PI;      // and reached the via point one turn down
  plan.waypoints[3].yaw = 0.75 - 2.0 * M_PI;
  plan.waypoints[4].yaw = 1.0 - 2.0 * M_PI;
  const std::vector<TrajectoryKnot> knots = straighten_yaw(scene, knots_from_waypoints(scene, plan), 0.05);
  EXPECT_NEAR(knots[2].yaw, 0.5, 1e-12);
  EXPECT_NEAR(knots[4].yaw, 1.0, 1e-12);
  for (std::size_t i = 1; i < knots.size(); ++i) EXPECT_GE(knots[i].yaw, knots[i - 1].yaw - 1e-12) << i;
}

TEST(PlanKnots, OpenSpaceLeavesOnlyTheTaskPoints) {
  const Scene scene = paper_scene();
  const std::vector<TrajectoryKnot> all = knots_from_waypoints(scene, paper_plan(scene));
  const std::vector<TrajectoryKnot> few = sparse_knots(scene, all, 0.05);
  ASSERT_EQ(few.size(), 3u);
  EXPECT_TRUE(few[1].rest);
  // A huge clearance keeps every waypoint (no straight motion is clear).
  EXPECT_EQ(sparse_knots(scene, all, 5.0).size(), all.size());
}

TEST(PlanSampling, TheFileEndsOnTheLastSampleAndChangesPayloadAtTheKnot) {
  const Scene scene = paper_scene();
  const std::vector<TrajectoryKnot> knots = sparse_knots(scene, knots_from_waypoints(scene, paper_plan(scene)), 0.05);
  const OptimizationResult r = optimize_trajectory(scene, knots);
  ASSERT_TRUE(r.converged);
  const std::vector<TrajectorySample> samples = sample_trajectory(scene, *r.trajectory, 0.005);
  EXPECT_DOUBLE_EQ(samples.back().t, r.duration);
  EXPECT_LE(samples[samples.size() - 1].t - samples[samples.size() - 2].t, 0.005 + 1e-12);
  for (const TrajectorySample& s : samples) EXPECT_EQ(s.payload, s.t < r.knot_times[1] ? 0.0 : 0.5) << s.t;
  EXPECT_THROW(sample_trajectory(scene, *r.trajectory, 0.0), std::invalid_argument);
}

// The file's grid is uniform and ends at the end: steps = ceil(T / dt) intervals of T / steps
// (the last one as long as the others: the old grid of multiples of dt left a shorter last
// interval, which the trajectory file's own rule of uniform times forbids). A duration within
// rounding of a whole number of steps is that number.
TEST(PlanSampling, TheGridIsUniformToTheEndAndNoCoarserThanDt) {
  const Scene scene = paper_scene();
  const OptimizationResult r = optimize_trajectory(scene, sparse_knots(scene, knots_from_waypoints(scene, paper_plan(scene)), 0.05));
  ASSERT_TRUE(r.converged);
  const double sliver_dt = r.duration / (1000.0 + 1e-12);  // a whole number of steps, to rounding
  const std::vector<TrajectorySample> a = sample_trajectory(scene, *r.trajectory, sliver_dt);
  ASSERT_EQ(a.size(), 1001u);
  EXPECT_EQ(a.back().t, r.duration);
  const double half_dt = r.duration / 1000.5;  // a remainder of half a step: 1001 steps of T / 1001
  const std::vector<TrajectorySample> b = sample_trajectory(scene, *r.trajectory, half_dt);
  ASSERT_EQ(b.size(), 1002u);
  EXPECT_EQ(b.back().t, r.duration);
  const double step = r.duration / 1001.0;
  EXPECT_LE(step, half_dt);
  for (std::size_t i = 1; i < b.size(); ++i) EXPECT_NEAR(b[i].t - b[i - 1].t, step, 1e-12) << "interval " << i;
}

}  // namespace
}  // namespace amflat
