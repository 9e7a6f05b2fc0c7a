// The trajectory audit against numbers computed here from the samples: margins, the
// consistency checks (and that tampering trips them), clearances against hand-computed
// geometry, and the input errors.
#include "amflat/verification/trajectory_audit.hpp"
#include "audit_detail.hpp"  // src/verification

#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/input_schedule.hpp"
#include "amflat/sim/simulate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

Scene shipped(const std::string& name) { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name); }

// The flat trajectory sampled every dt and mapped through the exact flatness map.
std::vector<TrajectorySample> mapped_samples(const Scene& scene, const FlatTrajectory& flat, double dt = 0.01) {
  Model model = make_model(scene);
  const int n = static_cast<int>(std::round((flat.end_time() - flat.start_time()) / dt));
  std::vector<TrajectorySample> samples;
  for (int i = 0; i <= n; ++i) {
    const double t = flat.start_time() + i * dt;
    const double payload = flat.payload_at(t);
    set_payload_mass(model, payload);
    const FlatnessMap map = flatness_map(model, flat.at(t));
    EXPECT_EQ(map.singularity, Singularity::None) << "t = " << t;
    samples.push_back(to_trajectory_sample(map, t, payload));
  }
  return samples;
}

const ConstraintMargin& constraint(const TrajectoryAudit& audit, const std::string& name) {
  for (const ConstraintMargin& c : audit.constraints)
    if (c.name == name) return c;
  throw std::runtime_error("no constraint " + name);
}

bool has_constraint(const TrajectoryAudit& audit, const std::string& name) {
  return std::any_of(audit.constraints.begin(), audit.constraints.end(),
                     [&](const ConstraintMargin& c) { return c.name == name; });
}

// The findings that contain every one of the given fragments.
int findings_with(const TrajectoryAudit& audit, std::initializer_list<std::string> fragments) {
  return static_cast<int>(std::count_if(audit.findings.begin(), audit.findings.end(), [&](const std::string& f) {
    return std::all_of(fragments.begin(), fragments.end(),
                       [&](const std::string& s) { return f.find(s) != std::string::npos; });
  }));
}

// "t = 3.42 s", as the findings write times.
std::string time_text(double t) {
  std::ostringstream s;
  s << "t = " << t << " s";
  return s.str();
}

std::string all_findings(const TrajectoryAudit& audit) {
  std::string s;
  for (const std::string& f : audit.findings) s += f + "\n";
  return s;
}

class PaperDeliveryAudit : public ::testing::Test {
 protected:
  Scene scene = shipped("paper_delivery.yaml");
  std::vector<TrajectorySample> samples = mapped_samples(scene, task_rest_to_rest(scene));

  // The sample in the middle of the first move (accelerating: thrust and torques away from hover).
  std::size_t moving_sample() const { return samples.size() / 6; }
};

TEST_F(PaperDeliveryAudit, FlatnessMapTrajectoryIsConsistentAndItsMarginsAreTheSamples) {
  const TrajectoryAudit audit = audit_trajectory(scene, samples);
  EXPECT_TRUE(audit.consistent);
  EXPECT_LT(audit.dynamics.max_relative_residual, 1e-9);
  // O(dt^2) differences at 10 ms, the pick-up (payload change at rest) inside.
  EXPECT_LT(audit.dynamics.max_velocity_mismatch, 1e-3);
  EXPECT_LT(audit.dynamics.max_acceleration_mismatch, 1e-3);

  const std::vector<std::string> names = {
      "thrust_min", "thrust_max", "tilt",  "tau_x", "tau_y", "tau_z", "tau1",  "tau2",      "q1_min",        "q1_max",
      "q2_min",     "q2_max",     "dq1",   "dq2",   "x_min", "x_max", "y_min", "y_max", "z_min", "z_max",
      "clearance",  "self_clearance"};
  ASSERT_EQ(audit.constraints.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(audit.constraints[i].name, names[i]);

  // max |tau_y| recomputed from the samples.
  std::size_t peak = 0;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (std::abs(samples[i].tau_B[1]) > std::abs(samples[peak].tau_B[1])) peak = i;
  const double tau_y = samples[peak].tau_B[1], limit = scene.robot.limits.base_torque_max[1];
  const ConstraintMargin& c = constraint(audit, "tau_y");
  EXPECT_EQ(c.unit, "N m");
  EXPECT_DOUBLE_EQ(c.worst, tau_y);
  EXPECT_DOUBLE_EQ(c.limit, std::copysign(limit, tau_y));
  EXPECT_DOUBLE_EQ(c.margin, limit - std::abs(tau_y));
  EXPECT_DOUBLE_EQ(c.time, samples[peak].t);
  EXPECT_DOUBLE_EQ(c.usage, std::abs(tau_y) / limit);
  EXPECT_GT(std::abs(tau_y), 0.1);  // the moves do load the base: not a vacuous peak

  // The lowest thrust and the extreme q1, the same way.
  double thrust = samples[0].thrust, q1_low = samples[0].q[0], q1_high = samples[0].q[0];
  for (const TrajectorySample& s : samples)
    thrust = std::min(thrust, s.thrust), q1_low = std::min(q1_low, s.q[0]), q1_high = std::max(q1_high, s.q[0]);
  const ActuatorLimits& a = scene.robot.limits;
  EXPECT_DOUBLE_EQ(audit.min_thrust, thrust);
  EXPECT_DOUBLE_EQ(constraint(audit, "thrust_min").margin, thrust - a.thrust_min);
  // Interval bounds: the usage counts from the middle of the range towards the bound.
  EXPECT_NEAR(constraint(audit, "thrust_min").usage,
              (0.5 * (a.thrust_min + a.thrust_max) - thrust) / (0.5 * (a.thrust_max - a.thrust_min)), 1e-12);
  const JointLimits& j1 = scene.robot.arm.links[0].limits;
  EXPECT_DOUBLE_EQ(constraint(audit, "q1_min").worst, q1_low);
  EXPECT_DOUBLE_EQ(constraint(audit, "q1_min").margin, q1_low - j1.q_min);
  EXPECT_NEAR(constraint(audit, "q1_min").usage, q1_low / j1.q_min, 1e-12);  // the range is symmetric about 0
  EXPECT_DOUBLE_EQ(constraint(audit, "q1_max").worst, q1_high);
  EXPECT_DOUBLE_EQ(constraint(audit, "q1_max").margin, j1.q_max - q1_high);
  EXPECT_EQ(constraint(audit, "q1_max").usage, 0.0);  // q1 stays below the middle of its range

  // The task's straight moves keep within every bound and clear of the obstacles.
  EXPECT_TRUE(audit.within_limits) << all_findings(audit);
  EXPECT_TRUE(audit.collision_free);
  EXPECT_EQ(audit.obstacle_contact_samples, 0);
  EXPECT_FALSE(audit.closest.empty());
  // The binding constraint has the largest usage.
  double highest = 0.0;
  for (const ConstraintMargin& m : audit.constraints) highest = std::max(highest, m.usage);
  EXPECT_EQ(constraint(audit, audit.binding_constraint).usage, highest);
}

TEST_F(PaperDeliveryAudit, FiniteDifferenceMismatchesShrinkAsDtSquaredAndTheAccelerationsAsDtToTheFourth) {
  AuditOptions options;
  options.clearance_stride = 10;
  const DynamicsConsistency coarse = audit_trajectory(scene, samples, options).dynamics;
  const DynamicsConsistency fine =
      audit_trajectory(scene, mapped_samples(scene, task_rest_to_rest(scene), 0.005), options).dynamics;
  EXPECT_NEAR(coarse.max_velocity_mismatch / fine.max_velocity_mismatch, 4.0, 0.5);
  // The accelerations by Simpson's rule where they are smooth: as dt^4.
  const double ratio = coarse.max_acceleration_mismatch / fine.max_acceleration_mismatch;
  EXPECT_GT(ratio, 10.0);
  EXPECT_LT(ratio, 18.0);
  EXPECT_LT(fine.max_relative_residual, 1e-9);
}

// `amflat simulate`'s plant under held inputs: hover, then a pulse of joint-1 torque that
// swings the arm out and back. The accelerations step where the inputs do (t = 0.2, 0.4,
// 0.6 s), which the interval differences see past.
TEST_F(PaperDeliveryAudit, SimulationWithSteppedInputsIsConsistent) {
  const Model model = make_model(scene);
  const ControlInput hover = static_hover_input(model, scene.task.start.q);
  InputSchedule inputs;
  for (const auto& [t, extra_tau1] : {std::pair{0.0, 0.0}, {0.2, 0.01}, {0.4, -0.01}, {0.6, 0.0}}) {
    InputRow row{t, hover, std::nullopt};
    row.u.tau_joints[0] += extra_tau1;
    inputs.rows.push_back(row);
  }
  SimulationOptions options;
  options.duration = 1.0;
  const std::vector<TrajectorySample> simulated =
      simulate_open_loop(model, hover_state(scene.task.start), inputs, options);
  const TrajectoryAudit audit = audit_trajectory(scene, simulated);
  EXPECT_TRUE(audit.consistent) << all_findings(audit);
  EXPECT_LT(audit.dynamics.max_relative_residual, 1e-9);
  // The O(dt^2) of the arm's fast swing at 10 ms (ddq2 bends sharply), not the steps.
  EXPECT_LT(audit.dynamics.max_velocity_mismatch, 2e-3);
  EXPECT_LT(audit.dynamics.max_acceleration_mismatch, 5e-3);
  // Not vacuous: ddq1 steps at t = 0.2 s (sample 20) by far more than that; a central
  // difference at the sample would have reported half the step.
  ASSERT_NEAR(simulated[20].t, 0.2, 1e-12);
  EXPECT_GT(std::abs(simulated[20].ddq[0] - simulated[19].ddq[0]), 1.0);
}

TEST_F(PaperDeliveryAudit, ScaledThrustShowsAsAResidualAtItsSample) {
  const std::size_t k = moving_sample();
  samples[k].thrust *= 1.1;
  const TrajectoryAudit audit = audit_trajectory(scene, samples);
  EXPECT_FALSE(audit.consistent);
  EXPECT_DOUBLE_EQ(audit.dynamics.time, samples[k].t);
  // 10 % of the thrust against the weight plus the applied forces (about twice the weight).
  EXPECT_GT(audit.dynamics.max_relative_residual, 0.02);
  EXPECT_LT(audit.dynamics.max_relative_residual, 0.06);
  // The thrust is no derivative: the finite differences are untouched.
  EXPECT_LT(audit.dynamics.max_velocity_mismatch, 1e-3);
  EXPECT_EQ(findings_with(audit, {"residual", time_text(samples[k].t)}), 1) << all_findings(audit);
}

TEST_F(PaperDeliveryAudit, ShiftedJointAngleShowsAsAVelocityMismatchNextToIt) {
  const std::size_t k = moving_sample();
  const double shift = 0.01, h = samples[k + 1].t - samples[k].t;
  samples[k].q[0] += shift;
  const TrajectoryAudit audit = audit_trajectory(scene, samples);
  EXPECT_FALSE(audit.consistent);
  EXPECT_EQ(audit.dynamics.velocity_mismatch_column, "dq1");
  // The intervals on either side of the sample see the shift over h.
  const double t = audit.dynamics.velocity_mismatch_time;
  EXPECT_TRUE(t == samples[k - 1].t || t == samples[k].t) << t;
  const std::size_t first = t == samples[k - 1].t ? k - 1 : k;
  const double mean_rate = 0.5 * (samples[first].dq[0] + samples[first + 1].dq[0]);
  EXPECT_NEAR(audit.dynamics.max_velocity_mismatch, shift / h / std::max(1.0, std::abs(mean_rate)), 1e-3);
  EXPECT_GT(audit.dynamics.max_velocity_mismatch, 10.0 * AuditOptions{}.derivative_tolerance);
  // Velocities against accelerations do not involve q.
  EXPECT_LT(audit.dynamics.max_acceleration_mismatch, 1e-3);
  std::ostringstream interval;
  interval << "between " << time_text(samples[first].t) << " and " << samples[first + 1].t << " s";
  EXPECT_EQ(findings_with(audit, {"velocities are not the derivatives", "dq1", interval.str()}), 1)
      << all_findings(audit);
}

TEST_F(PaperDeliveryAudit, AttitudeIsCheckedThroughTheEulerRates) {
  const std::size_t k = moving_sample();
  const double before = audit_trajectory(scene, samples).dynamics.max_velocity_mismatch;
  // A yaw wrapped by 2 pi from sample k on is the same motion.
  std::vector<TrajectorySample> wrapped = samples;
  for (std::size_t i = k; i < wrapped.size(); ++i) wrapped[i].rpy[2] -= 2.0 * M_PI;
  const TrajectoryAudit same = audit_trajectory(scene, wrapped);
  EXPECT_TRUE(same.consistent);
  EXPECT_NEAR(same.dynamics.max_velocity_mismatch, before, 1e-9);
  // A roll changed at one sample is not: Xi's first column is x_B, so it shows in wx.
  samples[k].rpy[0] += 0.01;
  const TrajectoryAudit changed = audit_trajectory(scene, samples);
  EXPECT_FALSE(changed.consistent);
  EXPECT_EQ(changed.dynamics.velocity_mismatch_column, "wx");
  EXPECT_NEAR(changed.dynamics.max_velocity_mismatch, 1.0, 0.05);  // 0.01 rad over 10 ms
}

TEST_F(PaperDeliveryAudit, ChangedAccelerationShowsInBothChecks) {
  const std::size_t k = moving_sample();
  samples[k].a_W.x() += 0.5;
  const TrajectoryAudit audit = audit_trajectory(scene, samples);
  EXPECT_FALSE(audit.consistent);
  EXPECT_EQ(audit.dynamics.acceleration_mismatch_column, "ax");
  EXPECT_DOUBLE_EQ(audit.dynamics.acceleration_mismatch_time, samples[k].t);
  // Both intervals of the sample carry half the change in their mean acceleration.
  EXPECT_NEAR(audit.dynamics.max_acceleration_mismatch, 0.25 / std::max(1.0, std::abs(samples[k].a_W.x() - 0.25)),
              1e-3);
  EXPECT_DOUBLE_EQ(audit.dynamics.time, samples[k].t);
  EXPECT_GT(audit.dynamics.max_relative_residual, 1e-3);
}

TEST_F(PaperDeliveryAudit, TorqueLimitBelowThePeakIsAViolationNamingJointAndTime) {
  std::size_t peak = 0;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (std::abs(samples[i].tau_joints[1]) > std::abs(samples[peak].tau_joints[1])) peak = i;
  const double tau2 = samples[peak].tau_joints[1];
  const double limit = 0.8 * std::abs(tau2);
  scene.robot.arm.links[1].limits.tau_max = limit;
  const TrajectoryAudit audit = audit_trajectory(scene, samples);
  EXPECT_FALSE(audit.within_limits);
  EXPECT_TRUE(audit.collision_free);
  EXPECT_TRUE(audit.consistent);
  const ConstraintMargin& c = constraint(audit, "tau2");
  EXPECT_DOUBLE_EQ(c.margin, limit - std::abs(tau2));
  EXPECT_LT(c.margin, 0.0);
  EXPECT_DOUBLE_EQ(c.worst, tau2);
  EXPECT_DOUBLE_EQ(c.time, samples[peak].t);
  EXPECT_NEAR(c.usage, 1.25, 1e-12);
  EXPECT_EQ(audit.binding_constraint, "tau2");
  EXPECT_EQ(findings_with(audit, {"joint 2 torque reaches 125 % of its limit", time_text(samples[peak].t)}), 1)
      << all_findings(audit);
}

// A k = 2 planar arm (links of 0.25 m and 0.2 m along x_B at q = 0, 0.1 m below the base
// origin) under a cylinder base of radius 0.3 m and height 0.1 m, as in test_collision.cpp.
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
  obstacles: )" + obstacles +
                         R"(
task:
  start: {xyz: [-2, 0, 1], q: [0, 0]}
  goal: {xyz: [-1, 0, 1], q: [0, 0]}
)",
                     "<test>");
}

// One second of static hover with a level base, yaw 0 and q = 0 at p_WB, every 10 ms.
std::vector<TrajectorySample> hover_samples(const Scene& scene, const Eigen::Vector3d& p_WB) {
  const Model model = make_model(scene);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(model.dof());
  const ControlInput u = static_hover_input(model, q);
  std::vector<TrajectorySample> samples(101);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    TrajectorySample& s = samples[i];
    s.t = 0.01 * static_cast<double>(i);
    s.p_WB = p_WB;
    s.q = s.dq = s.ddq = q;
    s.thrust = u.thrust;
    s.tau_B = u.tau_B;
    s.tau_joints = u.tau_joints;
  }
  return samples;
}

// A wall 0.2 m thick whose face is at x = 0.6: with the base at the origin the arm's tip (its
// capsule's end at x = 0.45, radius 0.02) is 0.13 m away; the base rim (radius 0.3) 0.3 m.
const char* const kWall = "[{type: box, size: [0.2, 2, 2], xyz: [0.7, 0, 1]}]";

// An attitude rate that curves fast at the file's coarsest rate (5 ms): w_y = sin(80 t) / 80,
// whose trapezoid error (dt^2 times its third derivative over 12: 1.3 % here) the check once
// took for an inconsistent file; Simpson's rule across two intervals is exact to 2e-4. A wrong
// dw_y at one sample is still found, and named.
TEST(DynamicsConsistencyCheck, FastCurvingAccelerationsAtFiveMillisecondsAreConsistent) {
  Model model;
  model.bare_bodies = {{2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal()}};
  set_payload_mass(model, 0.0);
  const double w = 80.0, h = 0.005;
  std::vector<TrajectorySample> samples;
  for (int i = 0; i <= 200; ++i) {
    TrajectorySample s;
    s.t = i * h;
    s.q = s.dq = s.ddq = s.tau_joints = Eigen::VectorXd::Zero(0);
    s.p_WB = s.v_W = s.a_W = s.rpy = s.w_B = s.dw_B = s.tau_B = Eigen::Vector3d::Zero();
    s.rpy.y() = -std::cos(w * s.t) / (w * w);  // pitch alone: w_y = d(pitch)/dt
    s.w_B.y() = std::sin(w * s.t) / w;
    s.dw_B.y() = std::cos(w * s.t);
    samples.push_back(s);
  }
  const DynamicsConsistency fine = verification_detail::check_dynamics_consistency(model, samples);
  EXPECT_LT(fine.max_acceleration_mismatch, 2e-4);
  samples[117].dw_B.y() += 0.05;
  const DynamicsConsistency wrong = verification_detail::check_dynamics_consistency(model, samples);
  EXPECT_GT(wrong.max_acceleration_mismatch, 0.02);
  EXPECT_EQ(wrong.acceleration_mismatch_column, "dwy");
  EXPECT_NEAR(wrong.acceleration_mismatch_time, samples[117].t, 1e-12);
}

TEST(TrajectoryAuditClearance, HoverNextToAWallHasTheHandComputedMargins) {
  const Scene scene = arm_scene(kWall);
  const TrajectoryAudit audit = audit_trajectory(scene, hover_samples(scene, {0, 0, 1}));
  EXPECT_TRUE(audit.consistent);
  EXPECT_LT(audit.dynamics.max_relative_residual, 1e-12);
  const ConstraintMargin& c = constraint(audit, "clearance");
  EXPECT_NEAR(c.worst, 0.13, 1e-6);
  EXPECT_DOUBLE_EQ(c.limit, 0.05);
  EXPECT_NEAR(c.margin, 0.13 - 0.05, 1e-6);
  EXPECT_EQ(audit.closest, "link 2 and obstacle 0 (box at (0.7, 0, 1))");
  // Link 2 passes under the base rim: from its top (0.1 - 0.02 below the origin) to the base's
  // bottom face (0.05 below it).
  const ConstraintMargin& self = constraint(audit, "self_clearance");
  EXPECT_NEAR(self.worst, 0.03, 1e-6);
  EXPECT_NEAR(self.margin, 0.03, 1e-6);
  EXPECT_DOUBLE_EQ(self.limit, 0.0);
  EXPECT_TRUE(audit.collision_free);
  EXPECT_TRUE(audit.within_limits);

  // A larger required clearance than the distance: violated by the difference, named.
  AuditOptions options;
  options.clearance = 0.2;
  const TrajectoryAudit strict = audit_trajectory(scene, hover_samples(scene, {0, 0, 1}), options);
  EXPECT_NEAR(constraint(strict, "clearance").margin, 0.13 - 0.2, 1e-6);
  EXPECT_FALSE(strict.collision_free);
  EXPECT_FALSE(strict.within_limits);
  EXPECT_EQ(findings_with(strict, {"clearance to the obstacles falls to 0.13 m", "link 2 and obstacle 0", "t = 0 s"}),
            1)
      << all_findings(strict);
}

TEST(TrajectoryAuditClearance, RobotInsideTheBoxIsACollisionWithoutCrashing) {
  const Scene scene = arm_scene(kWall);
  // The arm's tip 0.17 m into the wall on three samples, and the base centred in the wall
  // (overlapping deeply: where penetration depth would be asked of EPA) on the last one.
  std::vector<TrajectorySample> samples = hover_samples(scene, {0, 0, 1});
  for (std::size_t i = 40; i < 43; ++i) samples[i].p_WB.x() = 0.3;
  samples.back().p_WB = Eigen::Vector3d(0.7, 0, 1);
  const TrajectoryAudit audit = audit_trajectory(scene, samples);
  EXPECT_FALSE(audit.collision_free);
  EXPECT_FALSE(audit.within_limits);
  EXPECT_EQ(audit.obstacle_contact_samples, 4);
  const ConstraintMargin& c = constraint(audit, "clearance");
  EXPECT_EQ(c.worst, 0.0);  // contact: no depth measured
  EXPECT_DOUBLE_EQ(c.margin, -0.05);
  EXPECT_DOUBLE_EQ(c.time, samples[40].t);  // the first contact
  EXPECT_EQ(audit.closest.rfind("link 2 and obstacle 0", 0), 0u) << audit.closest;
  EXPECT_EQ(findings_with(audit, {"collides with an obstacle", "t = 0.4 s", "on 4 checked samples"}), 1)
      << all_findings(audit);
  // The jumps are not motion the velocities describe.
  EXPECT_FALSE(audit.consistent);

  // Every 7th sample (0, 7, .., 98, and the last): 42 and the last one overlap.
  AuditOptions sparse;
  sparse.clearance_stride = 7;
  EXPECT_EQ(audit_trajectory(scene, samples, sparse).obstacle_contact_samples, 2);
}

TEST(TrajectoryAuditClearance, EntriesWithNothingToMeasureAreOmitted) {
  const Scene open = arm_scene("[]");
  const TrajectoryAudit audit = audit_trajectory(open, hover_samples(open, {0, 0, 1}));
  EXPECT_FALSE(has_constraint(audit, "clearance"));
  EXPECT_TRUE(has_constraint(audit, "self_clearance"));
  EXPECT_TRUE(audit.closest.empty());
  EXPECT_TRUE(audit.collision_free);

  // k = 0: no self pairs.
  const Scene quad = shipped("quad_k0.yaml");
  const TrajectoryAudit q = audit_trajectory(quad, hover_samples(quad, quad.task.start.xyz_W));
  EXPECT_FALSE(has_constraint(q, "self_clearance"));
  // thrust_min, thrust_max, tilt, tau_x..z and the world bounds x_min .. z_max.
  EXPECT_EQ(q.constraints.size(), 12u + (quad.world.obstacles.empty() ? 0u : 1u));
  EXPECT_TRUE(q.consistent);
  EXPECT_DOUBLE_EQ(q.min_thrust, make_model(quad).total_mass() * quad.gravity);
}

std::string message_of(const Scene& scene, const std::vector<TrajectorySample>& samples,
                       const AuditOptions& options = {}) {
  try {
    audit_trajectory(scene, samples, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TrajectoryAuditErrors, EachBadInputIsNamed) {
  const Scene scene = arm_scene("[]");
  const std::vector<TrajectorySample> good = hover_samples(scene, {0, 0, 1});
  EXPECT_EQ(message_of(scene, {good[0]}), "trajectory audit: 1 samples given, at least 2 are needed");

  std::vector<TrajectorySample> s = good;
  s[3].t = s[2].t;
  EXPECT_EQ(message_of(scene, s),
            "trajectory sample 3 (t = 0.02 s): times must increase (the previous sample is at t = 0.02 s; a time "
            "repeats only at a payload change)");

  // A payload change at an instant keeps the motion.
  s = good;
  s.insert(s.begin() + 4, s[3]);
  for (std::size_t i = 4; i < s.size(); ++i) s[i].payload = 0.2;
  EXPECT_EQ(message_of(scene, s), "(no error)");
  s[4].p_WB.x() += 0.01;
  EXPECT_EQ(message_of(scene, s),
            "trajectory sample 4 (t = 0.03 s): a payload change at an instant must keep the state (position, attitude, "
            "joints and their rates) of the sample before it");

  s = good;
  s[5].q = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(message_of(scene, s),
            "trajectory sample 5 (t = 0.05 s): q has 3 entries, but the scene's robot has 2 joints");
  s = good;
  s[1].tau_joints = Eigen::VectorXd::Zero(1);
  EXPECT_EQ(message_of(scene, s),
            "trajectory sample 1 (t = 0.01 s): tau_joints has 1 entries, but the scene's robot has 2 joints");
  s = good;
  s[0].ddq = Eigen::VectorXd();
  EXPECT_NE(message_of(scene, s).find("ddq has 0 entries"), std::string::npos);

  s = good;
  s[2].dq[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message_of(scene, s), "trajectory sample 2 (t = 0.02 s): column dq2 is not finite (nan)");
  s = good;
  s[4].tau_B.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message_of(scene, s), "trajectory sample 4 (t = 0.04 s): column tau_y is not finite (inf)");

  s = good;
  s[6].payload = -0.1;
  EXPECT_EQ(message_of(scene, s), "trajectory sample 6 (t = 0.06 s): payload -0.1 kg is negative");

  AuditOptions bad;
  bad.clearance_stride = 0;
  EXPECT_EQ(message_of(scene, good, bad), "trajectory audit: clearance_stride must be >= 1 (got 0)");
}

}  // namespace
}  // namespace amflat
