// The robustness trials (sim/robustness.hpp) and the disturbances they draw: each disturbance
// moves the flight the way physics says, a seed re-runs its trial exactly, the controller's
// observers remove what mass errors and an unknown payload leave, and a plan with no room
// fails the stage naming the limit.
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/robustness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace amflat {
namespace {

Scene paper_scene() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

// Only the given disturbance on; every other range zero.
DisturbanceRanges none() {
  DisturbanceRanges r;
  r.mass_error = r.com_offset = 0.0;
  r.noise.position = r.noise.attitude = r.noise.velocity = r.noise.rate = r.noise.joint = r.noise.joint_rate = 0.0;
  r.wind = r.turbulence = 0.0;
  r.drag_area = 0.0;
  r.motor_lag = r.joint_lag = 0.0;
  r.control_delay = false;
  return r;
}

class Robustness : public ::testing::Test {
 protected:
  Scene scene = paper_scene();
  Model model = make_model(scene);
  RestToRestTrajectory desired = task_rest_to_rest(scene);
  ClosedLoopOptions loop;

  // Mean of a sample quantity over the last second of a hover after the trajectory.
  template <class F>
  double final_hover_mean(const ClosedLoopResult& r, F&& f) {
    double sum = 0.0;
    int n = 0;
    for (const ClosedLoopSample& s : r.samples)
      if (s.actual.t > r.samples.back().actual.t - 1.0) sum += f(s), ++n;
    return sum / n;
  }
};

TEST_F(Robustness, AHeavierPlantHoversOnMoreThrust) {
  loop.hold_time = 3.0;
  const ClosedLoopResult nominal = simulate_closed_loop(model, desired, default_clf_qp_options(), loop);
  Disturbances d;
  d.mass_error = 0.1;
  const ClosedLoopResult heavy = simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d);
  auto thrust = [](const ClosedLoopSample& s) { return s.actual.thrust; };
  // Hovering with the 0.5 kg parcel: the weight, 10 % more of it.
  const double weight = (model.total_mass() + 0.5) * model.gravity;
  EXPECT_NEAR(final_hover_mean(nominal, thrust), weight, 1e-3 * weight);
  EXPECT_NEAR(final_hover_mean(heavy, thrust), 1.1 * weight, 2e-3 * weight);
}

TEST_F(Robustness, ASteadyWindIsHeldByLeaningIntoIt) {
  loop.hold_time = 4.0;
  Disturbances d;
  d.wind.mean_W = Eigen::Vector3d(3.0, 0.0, 0.0);  // blowing towards +x
  d.wind.drag_area = 0.1;
  const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d);
  ASSERT_TRUE(r.summary.completed) << r.summary.failure;
  // At hover the drag is 1/2 rho C_d A w^2 along +x; the thrust's horizontal part cancels it.
  const double drag = 0.5 * 1.225 * 0.1 * 9.0;
  const double lean_x = final_hover_mean(r, [](const ClosedLoopSample& s) {
    return s.actual.thrust * rotation_from_rpy(s.actual.rpy).col(2).x();
  });
  EXPECT_NEAR(lean_x, -drag, 0.02 * drag);
  // And the observer holds the position against it.
  EXPECT_LT(r.summary.channels[0].final, 1e-3);
}

TEST_F(Robustness, AMotorLagDelaysTheThrust) {
  Disturbances lagged;
  lagged.motor_lag = 0.03;
  const ClosedLoopResult slow = simulate_closed_loop(model, desired, default_clf_qp_options(), loop, lagged);
  const ClosedLoopResult quick = simulate_closed_loop(model, desired, default_clf_qp_options(), loop);
  ASSERT_TRUE(slow.summary.completed) << slow.summary.failure;
  // The applied thrust trails the commanded chain: behind it where the thrust rises.
  double behind = 0.0;
  for (std::size_t i = 0; i < slow.samples.size(); ++i) {
    const double chain = slow.updates[i * 10].thrust;  // the samples are every 10 updates
    behind = std::max(behind, chain - slow.samples[i].actual.thrust);
  }
  EXPECT_GT(behind, 0.01);
  EXPECT_GT(slow.summary.channels[0].max, 10.0 * quick.summary.channels[0].max);
}

TEST_F(Robustness, ASeedReRunsItsTrialExactlyOnAnyNumberOfThreads) {
  RobustnessOptions o;
  o.trials = 4;
  o.ranges.drag_area = 0.05;
  o.jobs = 1;
  const RobustnessResult one = run_robustness_trials(model, desired, default_clf_qp_options(), loop, o);
  o.jobs = 3;
  const RobustnessResult three = run_robustness_trials(model, desired, default_clf_qp_options(), loop, o);
  ASSERT_EQ(one.outcomes.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(one.outcomes[i].seed, i + 1);
    EXPECT_EQ(one.outcomes[i].max_com_error, three.outcomes[i].max_com_error);
    EXPECT_EQ(one.outcomes[i].joint_error, three.outcomes[i].joint_error);
  }
  // Trial 3 alone, as `track --trial 3` flies it.
  const ClosedLoopResult alone =
      simulate_closed_loop(model, desired, default_clf_qp_options(), loop, draw_trial(model, o.ranges, 3));
  const TrialOutcome again = trial_outcome(alone, 3, desired.start_time() + o.settle_time, loop.tolerances);
  EXPECT_EQ(again.max_com_error, one.outcomes[2].max_com_error);
  EXPECT_EQ(again.success, one.outcomes[2].success);
  // A joint's range is reported signed, within the range where the trials kept it (a
  // magnitude once made q1_max read 1.17 rad against its limit 0 for q1 = -1.17).
  for (const LimitUse& u : one.worst_limits)
    if (u.name == "q1_max") {
      EXPECT_LT(u.value, 0.0);  // q1 flies within [-1.2, -0.3]: its closest approach to q1_max is negative
    }
  for (const LimitUse& u : one.worst_limits)
    for (int i = 0; i < model.dof(); ++i)
      if (u.name == "q" + std::to_string(i + 1) + "_max" || u.name == "q" + std::to_string(i + 1) + "_min") {
        EXPECT_GE(u.value, model.joints[i].limits.q_min - 1e-3) << u.name;
        EXPECT_LE(u.value, model.joints[i].limits.q_max + 1e-3) << u.name;
      }
  // Different seeds draw different plants.
  const Disturbances a = draw_trial(model, o.ranges, 1), b = draw_trial(model, o.ranges, 2);
  EXPECT_NE(a.body_mass_errors, b.body_mass_errors);
  for (double e : a.body_mass_errors) EXPECT_LE(std::abs(e), o.ranges.mass_error);
  EXPECT_NEAR(a.wind.mean_W.norm(), o.ranges.wind, 1e-12);
}

// The trials share one schedule of the desired outputs and their maps (desired_schedule):
// a run read from it is the run that computes them, update for update, across the task's
// payload events; a schedule for other options is refused.
TEST_F(Robustness, TheSharedDesiredScheduleFliesTheSameRun) {
  RobustnessOptions o;
  o.ranges.drag_area = 0.05;
  const Disturbances d = draw_trial(model, o.ranges, 2);
  const ClosedLoopResult own = simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d);
  const DesiredSchedule schedule = desired_schedule(model, desired, loop);
  const ClosedLoopResult shared = simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d, &schedule);
  ASSERT_EQ(own.updates.size(), shared.updates.size());
  int events = 0;
  for (std::size_t i = 0; i < own.updates.size(); ++i) {
    const UpdateRecord &a = own.updates[i], &b = shared.updates[i];
    events += a.payload_event;
    ASSERT_EQ(a.payload_event, b.payload_event) << i;
    ASSERT_EQ(a.u_de, b.u_de) << "update " << i;
    ASSERT_EQ(a.errors.com, b.errors.com) << "update " << i;
    ASSERT_EQ(a.errors.joints, b.errors.joints) << "update " << i;
    ASSERT_EQ(a.thrust, b.thrust) << "update " << i;
  }
  EXPECT_GE(events, 1);  // the parcel's pick-up
  EXPECT_EQ(own.summary.feasible, shared.summary.feasible);
  ClosedLoopOptions longer = loop;
  longer.hold_time = 1.0;
  EXPECT_THROW(simulate_closed_loop(model, desired, default_clf_qp_options(), longer, d, &schedule), std::invalid_argument);
}

TEST_F(Robustness, MassErrorsOfTenPercentKeepTheTubeInEveryTrial) {
  RobustnessOptions o;
  o.trials = 8;
  o.ranges = none();
  o.ranges.mass_error = 0.1;
  const RobustnessResult r = run_robustness_trials(model, desired, default_clf_qp_options(), loop, o);
  EXPECT_EQ(r.status, "passed") << r.verdict;
  EXPECT_EQ(r.successes, 8) << r.verdict;
  EXPECT_LT(r.worst_com_error, 0.01);
  EXPECT_LT(r.worst_joint_error, 0.01);
  // Without the disturbance observer, the links' and the parcel's mass errors bend the arm
  // out of the tube.
  ClosedLoopOptions without = loop;
  without.v_observer_bandwidth = 0.0;
  const RobustnessResult bent = run_robustness_trials(model, desired, default_clf_qp_options(), without, o);
  EXPECT_GT(bent.worst_joint_error, 0.01);
  EXPECT_LT(bent.success_rate, 1.0);
}

TEST_F(Robustness, AnUnknownParcelLeavesNoSteadyError) {
  Scene light = scene;
  light.task.via[0].payload = 0.3;
  const Model m = make_model(light);
  const RestToRestTrajectory task = task_rest_to_rest(light);
  loop.hold_time = 6.0;
  Disturbances d;
  d.unknown_payload = true;
  const ClosedLoopResult r = simulate_closed_loop(m, task, default_clf_qp_options(), loop, d);
  ASSERT_TRUE(r.summary.completed) << r.summary.failure;
  const TrackingErrors& e = r.updates.back().errors;
  EXPECT_LT(e.com.cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT(e.joints.cwiseAbs().maxCoeff(), 0.01);
  // The observer is what removes the sag.
  ClosedLoopOptions without = loop;
  without.v_observer_bandwidth = 0.0;
  const ClosedLoopResult sag = simulate_closed_loop(m, task, default_clf_qp_options(), without, d);
  EXPECT_GT(sag.updates.back().errors.joints.cwiseAbs().maxCoeff(), 0.1);
}

TEST_F(Robustness, APlanWithNoRoomFailsTheStageNamingTheLimit) {
  // The nominal flight's base torque about y, made 99 % of its limit.
  const ClosedLoopResult nominal = simulate_closed_loop(model, desired, default_clf_qp_options(), loop);
  double tau_y = 0.0;
  for (const InputPeak& p : nominal.summary.peaks)
    if (p.name == "tau_y") tau_y = p.peak;
  ASSERT_GT(tau_y, 0.1);
  Scene fragile = scene;
  fragile.robot.limits.base_torque_max.y() = tau_y / 0.99;
  const Model m = make_model(fragile);
  RobustnessOptions o;
  o.trials = 10;
  o.ranges.drag_area = 0.05;
  const RobustnessResult r = run_robustness_trials(m, desired, default_clf_qp_options(), loop, o);
  EXPECT_EQ(r.status, "failed");
  EXPECT_LT(r.success_rate, 0.95);
  EXPECT_FALSE(r.failed_seeds.empty());
  // The torque that has no room reaches its bound, and the verdict says so.
  EXPECT_NE(r.verdict.find("at their bounds: tau_y"), std::string::npos) << r.verdict;
  for (const LimitUse& u : r.worst_limits)
    if (u.name == "tau_y") {
      EXPECT_GE(u.usage, 0.999);
    }
}

// The shipped paper_delivery plan itself, with +-10 % mass errors alone (every body, its
// inertia and the parcel drawn apart): every trial keeps the tube after the first 1.5 s. What
// the controller needed: the disturbance observer and the CoM observer at 20 rad/s with eps 0.1
// (with the old eps 0.25 and 4 rad/s, none of 20 did).
TEST(RobustPlan, ThePaperDeliveryPlanKeepsTheTubeUnderMassErrors) {
  PlanOptions o;
  o.robustness.trials = 20;
  o.robustness.ranges = none();
  o.robustness.ranges.mass_error = 0.1;
  const PlanResult r = plan_trajectory(paper_scene(), o);
  ASSERT_TRUE(r.feasible) << r.stage << ": " << r.failure;
  ASSERT_TRUE(r.robustness.has_value());
  EXPECT_EQ(r.robustness->status, "passed");
  EXPECT_EQ(r.robustness->successes, 20) << r.robustness->verdict;
  EXPECT_LT(r.robustness->worst_com_error, 0.01);
  EXPECT_LT(r.robustness->worst_joint_error, 0.01);
}

// A plan made with no room (minimum time with a 1 % actuator reserve: it flies its binding
// input at 99 %) fails at the robustness stage, which the verdict names with the limit.
TEST(RobustPlan, APlanAtItsLimitsFailsAtTheRobustnessStage) {
  PlanOptions o;
  o.optimizer.objective = "time";
  o.optimizer.reserves.actuator = 0.01;
  o.robustness.trials = 10;
  const PlanResult r = plan_trajectory(paper_scene(), o);
  ASSERT_TRUE(r.robustness.has_value()) << r.stage << ": " << r.failure;
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.stage, "robustness");
  EXPECT_LT(r.robustness->success_rate, 0.95);
  EXPECT_NE(r.failure.find("the limit used most: "), std::string::npos) << r.failure;
}

// The drag is the flight's own in still air too: a plant with a drag area and no wind flies
// the same plan off its track (it used to fly without any force unless the wind blew).
TEST_F(Robustness, InStillAirTheFlightsOwnDragActs) {
  Disturbances d;
  d.wind.drag_area = 0.5;
  const ClosedLoopResult dragged = simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d);
  const ClosedLoopResult free = simulate_closed_loop(model, desired, default_clf_qp_options(), loop);
  EXPECT_GT(dragged.summary.channels[0].max, 100.0 * free.summary.channels[0].max);
}

TEST_F(Robustness, NotANumberAnywhereInAVectorIsRefused) {
  for (int axis = 0; axis < 3; ++axis) {
    Disturbances d;
    d.base_com_offset_B[axis] = std::nan("");
    EXPECT_THROW(simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d), std::invalid_argument) << axis;
    Disturbances w;
    w.wind.mean_W[axis] = std::nan("");
    EXPECT_THROW(simulate_closed_loop(model, desired, default_clf_qp_options(), loop, w), std::invalid_argument) << axis;
  }
}

// The tube is always checked: a trial hovers at the end until 0.5 s past the settle time after
// the last payload change.
TEST_F(Robustness, ATrialAlwaysHasInstantsToCheck) {
  const double event = desired.payload_events().back(), end = desired.end_time();
  EXPECT_DOUBLE_EQ(trial_hold_time(desired, 1.5, 0.0), std::max(0.0, event + 2.0 - end));
  EXPECT_NEAR(trial_hold_time(desired, end + 1.0, 0.0), event + (end + 1.0) + 0.5 - end, 1e-12);  // a settle time longer than the plan
  EXPECT_DOUBLE_EQ(trial_hold_time(desired, 0.0, 3.0), 3.0);
}

TEST(RobustnessOptionsCheck, BadValuesAreNamed) {
  auto message = [](RobustnessOptions o) {
    try {
      check_robustness_options(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RobustnessOptions o;
  o.trials = kMaxTrials + 1;
  EXPECT_NE(message(o).find("trials"), std::string::npos);
  o = {};
  o.ranges.mass_error = -0.1;
  EXPECT_NE(message(o).find("mass error"), std::string::npos);
  o = {};
  o.ranges.wind = std::nan("");
  EXPECT_NE(message(o).find("wind"), std::string::npos);
  o = {};
  o.ranges.motor_lag = INFINITY;
  EXPECT_NE(message(o).find("motor lag"), std::string::npos);
  o = {};
  o.min_success = 1.5;
  EXPECT_NE(message(o).find("success"), std::string::npos);
  EXPECT_EQ(message(RobustnessOptions{}), "");
}

}  // namespace
}  // namespace amflat
