// Closed-loop tracking with the CLF-QP on the independent rigid-body plant (the paper's
// scene and its task flown as rest-to-rest moves with the payload pick-up at the via point).
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace amflat {
namespace {

Scene paper_scene() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

double max_error(const TrackingSummary& s, const std::string& unit) {
  double m = 0.0;
  for (const ChannelError& c : s.channels)
    if (c.unit == unit) m = std::max(m, c.max);
  return m;
}

// Offsets of 0.1 m on each CoM axis and 0.1 rad on yaw and each joint.
Eigen::VectorXd paper_offset() { return Eigen::VectorXd::Constant(6, 0.1); }

class PaperTask : public ::testing::Test {
 protected:
  Scene scene = paper_scene();
  Model model = make_model(scene);
  RestToRestTrajectory desired = task_rest_to_rest(scene);
};

TEST_F(PaperTask, PerfectModelTracksWithinOneMicro) {
  ASSERT_EQ(desired.payload_events().size(), 1u);
  ASSERT_GT(desired.end_time(), 5.0);
  const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), {});
  EXPECT_TRUE(r.summary.completed) << r.summary.failure;
  EXPECT_TRUE(r.summary.feasible);
  EXPECT_LT(max_error(r.summary, "m"), 1e-6);
  EXPECT_LT(max_error(r.summary, "rad"), 1e-6);
  EXPECT_EQ(r.summary.relaxed_updates, 0);
  EXPECT_DOUBLE_EQ(r.summary.tube_entry_time.value(), desired.start_time());
  EXPECT_EQ(r.summary.thrust_clipped_updates, 0);
  // The payload (0.5 kg) is really carried: the thrust rises by its weight.
  EXPECT_NEAR(r.samples.back().actual.thrust, model.total_mass() * 9.81 + 0.5 * 9.81, 1e-3);
  EXPECT_DOUBLE_EQ(r.samples.back().actual.payload, 0.5);
}

TEST_F(PaperTask, ZeroOrderHoldLeavesTheSamplingFloorThatTheRampRemoves) {
  // Held inputs miss the feedforward's change within each period: an error floor of order
  // G_v u_ff' Delta / 2 that halves with the period; the ramp's error falls as Delta^2.
  auto angle_error = [&](InputHold hold, double rate) {
    ClosedLoopOptions o;
    o.v_observer_bandwidth = 0.0;  // it would learn the floor as a bias
    o.hold = hold;
    o.control_rate = rate;
    return max_error(simulate_closed_loop(model, desired, default_clf_qp_options(), o).summary, "rad");
  };
  const double zoh_1k = angle_error(InputHold::ZeroOrder, 1000.0), zoh_2k = angle_error(InputHold::ZeroOrder, 2000.0);
  const double foh_1k = angle_error(InputHold::FirstOrderFeedforward, 1000.0);
  const double foh_2k = angle_error(InputHold::FirstOrderFeedforward, 2000.0);
  EXPECT_GT(zoh_1k, 1e-4);
  EXPECT_NEAR(zoh_1k / zoh_2k, 2.0, 0.3);
  EXPECT_NEAR(foh_1k / foh_2k, 4.0, 1.0);
  EXPECT_LT(foh_1k, 1e-3 * zoh_1k);
}

TEST_F(PaperTask, DefaultTuningEntersTheTubeWithinThreeSeconds) {
  Disturbances d;
  d.initial_offset = paper_offset();
  const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), {}, d);
  ASSERT_TRUE(r.summary.completed) << r.summary.failure;
  ASSERT_TRUE(r.summary.tube_entry_time.has_value());
  EXPECT_LT(*r.summary.tube_entry_time, 3.0);
  EXPECT_GT(*r.summary.tube_entry_time, 0.1);  // the offset is really there
  EXPECT_GT(r.summary.channels[0].max, 0.09);
  EXPECT_TRUE(r.summary.feasible);
  EXPECT_EQ(r.summary.relaxed_updates, 0);
  // Within the limits throughout.
  for (const InputPeak& p : r.summary.peaks)
    if (p.name != "thrust_min") {
      EXPECT_LE(p.peak, p.limit) << p.name;
    }
  EXPECT_GE(r.summary.measured_rate.value(), r.summary.guaranteed_rate);
}

// ln V(t) - ln V(0) against -rate t over the transient (before the pick-up, while V is
// above 1e-6 V0); returns the largest excess.
double decay_excess(const ClosedLoopResult& r, double until) {
  const double V0 = r.updates.front().V, rate = r.summary.guaranteed_rate;
  double worst = -std::numeric_limits<double>::infinity();
  for (const UpdateRecord& u : r.updates) {
    if (u.t > until || u.V < 1e-6 * V0) break;
    EXPECT_FALSE(u.saturated) << "t = " << u.t;
    worst = std::max(worst, std::log(u.V / V0) + rate * u.t);
  }
  return worst;
}

TEST_F(PaperTask, VDecaysAtTheGuaranteedRate) {
  const double pick_up = desired.payload_events().front();
  {  // The feedback objective: the nominal feedback meets the rate by itself, strictly (at
     // eps 0.25, where this offset's transient stays within the limits; the observers, which
     // learn the transient as a bias, off).
    Disturbances d;
    d.initial_offset = paper_offset();
    ClosedLoopOptions o;
    o.observer_bandwidth = o.v_observer_bandwidth = 0.0;
    ClfQpOptions feedback = default_clf_qp_options();
    feedback.clf.epsilon = 0.25;
    const ClosedLoopResult r = simulate_closed_loop(model, desired, feedback, o, d);
    EXPECT_LE(decay_excess(r, pick_up), 1e-12);
  }
  {  // The paper's form (momentum output, Q = I, min-norm v): the constraint binds all along
     // and V follows exp(-rate t) up to the sampling (5% in V at 1 kHz, less at 4 kHz).
    Disturbances d;
    d.initial_offset = paper_offset();
    d.initial_offset.head<3>().setZero();  // invisible to the momentum output
    const ClosedLoopResult r = simulate_closed_loop(model, desired, paper_clf_qp_options(), {}, d);
    int active = 0;
    for (const UpdateRecord& u : r.updates) active += u.t < pick_up && u.clf_active;
    EXPECT_GT(active, 0.9 * pick_up * 1000.0);
    const double excess_1k = decay_excess(r, pick_up);
    EXPECT_LT(excess_1k, 0.05);
    EXPECT_NEAR(r.summary.decay_excess.value(), excess_1k, 1e-9);  // the summary's figure is this one
    ClosedLoopOptions fast;
    fast.control_rate = 4000.0;
    EXPECT_LT(decay_excess(simulate_closed_loop(model, desired, paper_clf_qp_options(), fast, d), pick_up),
              0.5 * excess_1k);
    EXPECT_GE(r.summary.measured_rate.value(), r.summary.guaranteed_rate);
    EXPECT_NEAR(r.summary.guaranteed_rate, 0.131, 0.005);
  }
}

// The default gains are for errors of the tube's size: a step of a metre would command a flip
// (at eps 0.1 the position gain is 39 times eps 0.25's). The error is closed as if the
// reference stood at most 0.2 m away, so large offsets are flown back, not tipped over.
TEST_F(PaperTask, LargeOffsetsAreFlownBackWithoutTippingOver) {
  ClosedLoopOptions o;
  o.hold_time = 6.0;
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(2.0, 2.0, 0.0),
                                        Eigen::Vector3d(0.0, 0.0, -3.0)}) {
    Disturbances d;
    d.initial_offset = Eigen::VectorXd::Zero(6);
    d.initial_offset.head<3>() = offset;
    const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), o, d);
    SCOPED_TRACE(offset.transpose());
    ASSERT_TRUE(r.summary.completed) << r.summary.failure;
    double tilt = 0.0;
    for (const UpdateRecord& u : r.updates) tilt = std::max(tilt, tilt_from_rpy(u.rpy));
    EXPECT_LT(tilt, 1.2);  // rad: never near tipping over
    ASSERT_TRUE(r.summary.tube_entry_time.has_value());
    EXPECT_LT(r.updates.back().errors.com.norm(), 1e-3);
  }
  // Without the saturation the same gains tip the base over from a metre away.
  ClfQpOptions raw = default_clf_qp_options();
  raw.error_saturation = 0.0;
  Disturbances d;
  d.initial_offset = Eigen::VectorXd::Zero(6);
  d.initial_offset.head<3>() = Eigen::Vector3d(1.0, 1.0, 0.0);
  EXPECT_FALSE(simulate_closed_loop(model, desired, raw, o, d).summary.completed);
}

// The default plant step (one RK4 step per 1 ms period) flies the same motion as four.
TEST_F(PaperTask, OnePlantStepPerPeriodAgreesWithFour) {
  ClosedLoopOptions one, four;
  ASSERT_EQ(one.substeps, 1);
  four.substeps = 4;
  const ClosedLoopResult a = simulate_closed_loop(model, desired, default_clf_qp_options(), one);
  const ClosedLoopResult b = simulate_closed_loop(model, desired, default_clf_qp_options(), four);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double worst = 0.0, angle = 0.0;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    worst = std::max(worst, (a.samples[i].actual.p_WB - b.samples[i].actual.p_WB).norm());
    angle = std::max(angle, (a.samples[i].actual.q - b.samples[i].actual.q).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(angle, 1e-10);
}

TEST_F(PaperTask, MassErrorAndUnknownPayloadStayStableAndBounded) {
  for (double mass_error : {0.1, -0.1})
    for (bool unknown_payload : {false, true}) {
      Disturbances d;
      d.mass_error = mass_error;
      d.unknown_payload = unknown_payload;
      ClosedLoopOptions o;
      o.hold_time = unknown_payload ? 8.0 : 3.0;  // the arm's sag under the unknown parcel settles slowly
      const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), o, d);
      SCOPED_TRACE(std::to_string(mass_error) + (unknown_payload ? " unknown payload" : ""));
      EXPECT_TRUE(r.summary.completed) << r.summary.failure;
      EXPECT_LT(max_error(r.summary, "m"), 0.5);  // measured: 0.17 m (mass), 0.38 m (unknown parcel)
      if (!unknown_payload) {
        // The acceleration-bias observer removes the steady offset a mass error leaves.
        EXPECT_LT(r.summary.channels[2].final, 1e-3);
        EXPECT_TRUE(r.summary.feasible);
      }
      // Bounded and settling: the last second of the hover moves less than 1 cm.
      const ClosedLoopSample& end = r.samples.back();
      const ClosedLoopSample& second_before = r.samples[r.samples.size() - 101];
      EXPECT_LT((end.actual.p_WB - second_before.actual.p_WB).norm(), 1e-2);
      EXPECT_LT(end.actual.v_W.norm(), 1e-2);
      EXPECT_LT(end.actual.w_B.norm(), 1e-2);
    }
}

TEST_F(PaperTask, WithoutTheObserverAMassErrorLeavesAnOffset) {
  Disturbances d;
  d.mass_error = 0.1;
  ClosedLoopOptions o;
  o.hold_time = 3.0;
  o.observer_bandwidth = o.v_observer_bandwidth = 0.0;
  const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), o, d);
  // c'' is inferred from the thrust through the model's mass: 10 % more mass reads as a
  // steady 1 m/s^2 upward acceleration, held by an offset of the CoM height (over twice the
  // tube at the default gains).
  EXPECT_GT(r.summary.channels[2].final, 0.02);
  EXPECT_FALSE(r.summary.feasible);
}

TEST_F(PaperTask, LimitsTooTightAreReportedAsInfeasible) {
  Scene tight = scene;
  tight.robot.limits.base_torque_max = Eigen::Vector3d::Constant(0.05);
  Disturbances d;
  d.initial_offset = paper_offset();
  const ClosedLoopResult r = simulate_closed_loop(make_model(tight), desired, default_clf_qp_options(), {}, d);
  EXPECT_FALSE(r.summary.feasible);
  EXPECT_GT(r.summary.relaxed_updates, 0);
  EXPECT_GT(r.summary.max_slack, 0.0);
  bool named = false;
  for (const std::string& f : r.summary.findings) named |= f.find("could not be met within the input limits") != std::string::npos;
  EXPECT_TRUE(named);
  // The applied base torques never exceed the bound, whatever happens.
  for (const InputPeak& p : r.summary.peaks)
    if (p.name.rfind("tau_", 0) == 0) {
      EXPECT_LE(p.peak, 0.05 + 1e-12) << p.name;
    }
}

TEST_F(PaperTask, MeasurementNoiseGivesErrorsOfItsOwnSize) {
  Disturbances d;
  d.noise.position = 0.002;
  d.noise.attitude = 0.002;
  d.noise.velocity = 0.01;
  d.noise.rate = 0.01;
  d.noise.joint = 0.001;
  d.noise.joint_rate = 0.01;
  const ClosedLoopResult r = simulate_closed_loop(model, desired, default_clf_qp_options(), {}, d);
  EXPECT_TRUE(r.summary.completed);
  EXPECT_LT(r.summary.channels[0].rms, 0.002);
  EXPECT_GT(r.summary.channels[0].rms, 1e-5);
  EXPECT_LT(max_error(r.summary, "m"), 0.01);
  // Same seed, same run.
  const ClosedLoopResult again = simulate_closed_loop(model, desired, default_clf_qp_options(), {}, d);
  EXPECT_EQ(again.samples.back().actual.p_WB, r.samples.back().actual.p_WB);
}

TEST_F(PaperTask, BadOptionsAreRejected) {
  ClosedLoopOptions o;
  o.control_rate = 0.0;
  EXPECT_THROW(simulate_closed_loop(model, desired, default_clf_qp_options(), o), std::invalid_argument);
  Disturbances d;
  d.initial_offset = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(simulate_closed_loop(model, desired, default_clf_qp_options(), {}, d), std::invalid_argument);
  d = {};
  d.mass_error = -1.0;
  EXPECT_THROW(simulate_closed_loop(model, desired, default_clf_qp_options(), {}, d), std::invalid_argument);
}

}  // namespace
}  // namespace amflat
