// Simulation of both plants: conservation laws, hover, the textbook multirotor, payload
// events, zero-order hold and divergence handling.
#include "amflat/model/hover.hpp"
#include "amflat/model/kinematics.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/sim/simulate.hpp"
#include "random_models.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

ControlInput zero_input(int k) {
  ControlInput u;
  u.tau_joints = Eigen::VectorXd::Zero(k);
  return u;
}

// Runs a plant for `steps` steps of dt under a constant input, checking `invariant` stays put.
template <class Invariant>
double max_relative_drift(Plant& plant, const ControlInput& u, double dt, int steps, Invariant&& invariant) {
  const Eigen::VectorXd initial = invariant(plant.state());
  double worst = 0.0;
  for (int i = 0; i < steps; ++i) {
    plant.step(dt, u);
    const Eigen::VectorXd now = invariant(plant.state());
    worst = std::max(worst, (now - initial).norm() / std::max(1.0, initial.norm()));
  }
  return worst;
}

class PlantTest : public ::testing::TestWithParam<PlantModel> {};

TEST_P(PlantTest, WithoutGravityOrInputsEnergyAndMomentaAreConserved) {
  testing::RandomRobots random(7);
  for (int k : {0, 2, 3}) {
    const Model model = random.model(k, false, 0.3, /*gravity=*/0.0);
    RigidBodyState s = random.state(k);
    s.R_WB = rotation_from_rpy({0.2, -0.3, 0.5});  // away from the reduced model's singularity
    s.v_B *= 0.3;
    s.w_B *= 0.3;
    s.dq *= 0.5;
    auto plant = make_plant(GetParam(), model, s);
    const double drift = max_relative_drift(*plant, zero_input(k), 1e-3, 2000, [&](const RigidBodyState& x) {
      const SystemMomentum h = system_momentum(model, x);
      Eigen::VectorXd v(7);
      v << kinetic_energy(model, x), h.linear_W, h.angular_W;
      return v;
    });
    EXPECT_LT(drift, 1e-9) << "k = " << k;
  }
}

TEST_P(PlantTest, UnderGravityTotalEnergyIsConserved) {
  testing::RandomRobots random(8);
  for (int k : {1, 2, 6}) {
    const Model model = random.model(k, k != 6, 0.2);
    RigidBodyState s = random.state(k);
    s.R_WB = rotation_from_rpy({-0.1, 0.2, 1.0});
    s.w_B *= 0.3;
    s.dq *= 0.5;
    auto plant = make_plant(GetParam(), model, s);
    const double drift = max_relative_drift(*plant, zero_input(k), 1e-3, 1000, [&](const RigidBodyState& x) {
      Eigen::VectorXd e(1);
      e << kinetic_energy(model, x) + potential_energy(model, x);
      return e;
    });
    EXPECT_LT(drift, 1e-9) << "k = " << k;
  }
}

TEST_P(PlantTest, StaticHoverStaysInPlace) {
  testing::RandomRobots random(9);
  for (int k : {0, 2, 3}) {
    const Model model = random.model(k, k == 2, 0.4);
    TaskPoint p;
    p.xyz_W = {0.5, -1.0, 2.0};
    p.yaw = 0.7;
    p.q = random.vector(k, -2, 2);
    auto plant = make_plant(GetParam(), model, hover_state(p));
    const ControlInput u = static_hover_input(model, p.q);
    EXPECT_NEAR(u.thrust, model.total_mass() * model.gravity, 1e-12);
    for (int i = 0; i < 2000; ++i) plant->step(1e-3, u);
    const RigidBodyState s = plant->state();
    EXPECT_LT((s.p_WB - p.xyz_W).norm(), 1e-9);
    EXPECT_LT((s.q - p.q).norm(), 1e-9);
    EXPECT_LT(s.v_B.norm() + s.w_B.norm(), 1e-9);
  }
}

TEST_P(PlantTest, PayloadGraspChangesMassWithVelocitiesContinuous) {
  testing::RandomRobots random(10);
  const int k = 2;
  Model model = random.model(k, true, 0.0);
  const double m0 = model.total_mass();
  RigidBodyState s = random.state(k);
  s.R_WB = rotation_from_rpy({0.1, 0.1, 0.1});
  auto plant = make_plant(GetParam(), model, s);
  plant->step(1e-3, zero_input(k));
  const RigidBodyState before = plant->state();
  const Eigen::Vector3d com_before = system_com_W(plant->model(), before);
  plant->set_payload_mass(0.8);
  const RigidBodyState after = plant->state();
  EXPECT_NEAR(plant->model().total_mass(), m0 + 0.8, 1e-12);
  EXPECT_LT((after.v_B - before.v_B).norm() + (after.w_B - before.w_B).norm() + (after.dq - before.dq).norm(), 1e-12);
  // The CoM moves towards the payload point by payload / total of the distance.
  Model loaded = model;
  set_payload_mass(loaded, 0.8);
  const Eigen::Vector3d com_after = system_com_W(loaded, after);
  ArmFrames<double> frames;
  arm_frames<double>(model, after.q, frames);
  const Eigen::Vector3d payload_W =
      after.p_WB + after.R_WB * (frames.p_B_i[k] + frames.R_B_i[k] * model.payload_offset_k);
  EXPECT_LT((com_after - (m0 * com_before + 0.8 * payload_W) / (m0 + 0.8)).norm(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Plants, PlantTest, ::testing::Values(PlantModel::RigidBody, PlantModel::Reduced),
                         [](const auto& param_info) { return param_info.param == PlantModel::RigidBody ? "rigid" : "reduced"; });

TEST(Multirotor, RigidBodyModelIsTheTextbookNewtonEuler) {
  testing::RandomRobots random(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Model model = random.model(0, true);
    const RigidBodyState s = random.state(0);
    const ControlInput u = random.input(0);
    const RigidBodyAcceleration a = rigid_body_forward_dynamics(model, s, u);
    const double m = model.total_mass();
    const Eigen::Matrix3d& I = model.bodies[0].inertia_com;
    // m a_W = R T e3 - m g e3 and I dw + w x I w = tau.
    const Eigen::Vector3d a_W = base_acceleration_W(s, a);
    EXPECT_LT((m * a_W - (s.R_WB * Eigen::Vector3d(0, 0, u.thrust) - m * model.gravity * Eigen::Vector3d::UnitZ()))
                  .norm(),
              1e-11);
    EXPECT_LT((I * a.dw_B + s.w_B.cross(I * s.w_B) - u.tau_B).norm(), 1e-11);
  }
}

TEST(Multirotor, HandCheckedVerticalAndYawAcceleration) {
  // 2 kg, Izz 0.04: T = 25 N gives a_z = 25/2 - 9.81 = 2.69 m/s^2; tau_z = 0.1 gives 2.5 rad/s^2.
  Model model;
  model.gravity = 9.81;
  model.bare_bodies = {{2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal()}};
  set_payload_mass(model, 0.0);
  RigidBodyState s;
  ControlInput u;
  u.thrust = 25.0;
  u.tau_B = {0.0, 0.0, 0.1};
  const RigidBodyAcceleration a = rigid_body_forward_dynamics(model, s, u);
  EXPECT_NEAR(a.dv_B.z(), 2.69, 1e-12);
  EXPECT_NEAR(a.dw_B.z(), 2.5, 1e-12);
  EXPECT_NEAR(a.dv_B.head<2>().norm() + a.dw_B.head<2>().norm(), 0.0, 1e-15);
}

TEST(OpenLoop, ZeroOrderHoldSwitchesExactlyAtRowTimes) {
  // k = 0, level: z(t) is piecewise quadratic; RK4 integrates it exactly when steps end at the
  // switch time 0.0155 s, which is not on the 1 ms grid.
  Model model;
  model.bare_bodies = {{2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal()}};
  set_payload_mass(model, 0.0);
  const double g = model.gravity, m = 2.0;
  InputSchedule schedule;
  schedule.rows.push_back({0.0, ControlInput{m * g, Eigen::Vector3d::Zero(), Eigen::VectorXd()}, std::nullopt});
  schedule.rows.push_back({0.0155, ControlInput{m * g + 4.0, Eigen::Vector3d::Zero(), Eigen::VectorXd()}, std::nullopt});
  RigidBodyState start;
  start.p_WB = {0, 0, 1};
  SimulationOptions options;
  options.duration = 0.1;
  options.output_dt = 0.01;
  const auto samples = simulate_open_loop(model, start, schedule, options);
  ASSERT_EQ(samples.size(), 11u);
  for (const TrajectorySample& s : samples) {
    const double tau = std::max(0.0, s.t - 0.0155);
    EXPECT_NEAR(s.p_WB.z(), 1.0 + 0.5 * (4.0 / m) * tau * tau, 1e-13) << "t = " << s.t;
    EXPECT_NEAR(s.v_W.z(), (4.0 / m) * tau, 1e-12);
    EXPECT_NEAR(s.a_W.z(), s.t >= 0.0155 ? 2.0 : 0.0, 1e-12);
  }
}

TEST(OpenLoop, PayloadEventInTheScheduleNeedsMoreThrust) {
  // Hover with 0.5 kg picked up at t = 0.5 s; the schedule raises the thrust at the same row.
  testing::RandomRobots random(12);
  Model model = random.model(2, true, 0.0);
  TaskPoint p;
  p.xyz_W = {0, 0, 1};
  p.q = Eigen::Vector2d(-1.0, 0.5);
  Model loaded = model;
  set_payload_mass(loaded, 0.5);
  InputSchedule schedule;
  schedule.rows.push_back({0.0, static_hover_input(model, p.q), 0.0});
  schedule.rows.push_back({0.5, static_hover_input(loaded, p.q), 0.5});
  SimulationOptions options;
  options.duration = 1.0;
  for (PlantModel plant : {PlantModel::RigidBody, PlantModel::Reduced}) {
    options.plant = plant;
    const auto samples = simulate_open_loop(model, hover_state(p), schedule, options);
    EXPECT_DOUBLE_EQ(samples.front().payload, 0.0);
    EXPECT_DOUBLE_EQ(samples.back().payload, 0.5);
    EXPECT_NEAR(samples.back().thrust, loaded.total_mass() * model.gravity, 1e-12);
    EXPECT_LT((samples.back().p_WB - p.xyz_W).norm(), 1e-9);
  }
}

// A hover at (0, 0, 2) with random joint angles, and inputs perturbed from its static hover.
struct PerturbedHover {
  TaskPoint point;
  ControlInput input;
};
PerturbedHover perturbed_hover(testing::RandomRobots& random, const Model& model, double thrust_factor,
                               const Eigen::Vector3d& extra_tau_B) {
  PerturbedHover h;
  h.point.xyz_W = {0, 0, 2};
  h.point.q = random.vector(model.dof(), -1, 1);
  h.input = static_hover_input(model, h.point.q);
  h.input.thrust *= thrust_factor;
  h.input.tau_B += extra_tau_B;
  return h;
}

// The last sample of a 1 s open-loop run from hover at p under u, for both plants.
std::pair<TrajectorySample, TrajectorySample> final_samples_of_both_plants(const Model& model, const TaskPoint& p,
                                                                          const ControlInput& u, double dt) {
  SimulationOptions options;
  options.duration = 1.0;
  options.dt = dt;
  options.plant = PlantModel::RigidBody;
  TrajectorySample rigid = simulate_open_loop(model, hover_state(p), constant_schedule(u), options).back();
  options.plant = PlantModel::Reduced;
  TrajectorySample reduced = simulate_open_loop(model, hover_state(p), constant_schedule(u), options).back();
  return {rigid, reduced};
}

TEST(OpenLoop, BothPlantsConvergeToTheSameMotionAtFourthOrder) {
  // A violent motion (joint rates ~60 rad/s): the plants integrate different coordinates, so
  // they differ by their RK4 truncation errors, which must shrink 16-fold per halved step.
  testing::RandomRobots random(13);
  const int k = 3;
  const Model model = random.model(k, false, 0.2);
  auto [p, u] = perturbed_hover(random, model, 1.0, {0.05, -0.03, 0.02});
  u.tau_joints += random.vector(k, -0.2, 0.2);
  double previous_gap = 0.0;
  for (double dt : {1e-3, 5e-4}) {
    const auto [a, b] = final_samples_of_both_plants(model, p, u, dt);
    EXPECT_GT((a.p_WB - p.xyz_W).norm(), 0.5);  // it did move
    const double gap = (a.p_WB - b.p_WB).norm() + (a.rpy - b.rpy).norm() + (a.q - b.q).norm();
    if (previous_gap > 0.0) {
      EXPECT_GT(previous_gap / gap, 12.0);
      EXPECT_LT(gap, 3e-7);
    }
    previous_gap = gap;
  }
}

TEST(OpenLoop, BothPlantsAgreeOnAGentleMotion) {
  testing::RandomRobots random(16);
  const int k = 2;
  const Model model = random.model(k, true, 0.3);
  auto [p, u] = perturbed_hover(random, model, 1.05, {0.01, -0.02, 0.01});
  u.tau_joints += random.vector(k, -0.01, 0.01);
  const auto [a, b] = final_samples_of_both_plants(model, p, u, 1e-3);
  EXPECT_GT((a.p_WB - p.xyz_W).norm(), 0.05);
  EXPECT_LT((a.p_WB - b.p_WB).norm(), 1e-10);
  EXPECT_LT((a.rpy - b.rpy).norm(), 1e-10);
  EXPECT_LT((a.q - b.q).norm(), 1e-10);
  EXPECT_LT((a.a_W - b.a_W).norm() + (a.dw_B - b.dw_B).norm() + (a.ddq - b.ddq).norm(), 1e-8);
}

TEST(OpenLoop, SampledVelocityAndAccelerationAreTheDerivativesOfPosition) {
  testing::RandomRobots random(14);
  const Model model = random.model(2, true, 0.0);
  const auto [p, u] = perturbed_hover(random, model, 1.1, {0.05, -0.08, 0.02});
  SimulationOptions options;
  options.duration = 0.5;
  options.output_dt = 1e-3;
  const auto s = simulate_open_loop(model, hover_state(p), constant_schedule(u), options);
  const double h = options.output_dt;
  for (std::size_t i = 100; i + 1 < s.size(); i += 100) {
    const Eigen::Vector3d v_fd = (s[i + 1].p_WB - s[i - 1].p_WB) / (2 * h);
    const Eigen::Vector3d a_fd = (s[i + 1].v_W - s[i - 1].v_W) / (2 * h);
    EXPECT_LT((v_fd - s[i].v_W).norm(), 1e-5 * std::max(1.0, s[i].v_W.norm()));
    EXPECT_LT((a_fd - s[i].a_W).norm(), 1e-4 * std::max(1.0, s[i].a_W.norm()));
    const Eigen::VectorXd ddq_fd = (s[i + 1].dq - s[i - 1].dq) / (2 * h);
    EXPECT_LT((ddq_fd - s[i].ddq).norm(), 1e-4 * std::max(1.0, s[i].ddq.norm()));
  }
}

TEST(OpenLoop, GraspAndReleaseInMotionAgreeBetweenPlants) {
  // Payload events while moving, for an arm (payload on link k) and k = 0 (payload on the base).
  testing::RandomRobots random(17);
  for (int k : {0, 2}) {
    const Model model = random.model(k, true, 0.0);
    const auto [p, u] = perturbed_hover(random, model, 1.05, {0.01, -0.02, 0.01});
    InputSchedule schedule;
    schedule.rows.push_back({0.0, u, std::nullopt});
    schedule.rows.push_back({0.3, u, 0.6});   // grasp
    schedule.rows.push_back({0.7, u, 0.0});   // release
    SimulationOptions options;
    options.duration = 1.0;
    options.plant = PlantModel::RigidBody;
    const auto rigid = simulate_open_loop(model, hover_state(p), schedule, options);
    options.plant = PlantModel::Reduced;
    const auto reduced = simulate_open_loop(model, hover_state(p), schedule, options);
    EXPECT_DOUBLE_EQ(rigid[50].payload, 0.6);
    EXPECT_DOUBLE_EQ(rigid.back().payload, 0.0);
    EXPECT_GT((rigid.back().p_WB - p.xyz_W).norm(), 0.02);
    EXPECT_LT((rigid.back().p_WB - reduced.back().p_WB).norm(), 1e-10) << "k = " << k;
    EXPECT_LT((rigid.back().rpy - reduced.back().rpy).norm(), 1e-9) << "k = " << k;
    // Carrying 0.6 kg more with the same thrust slows the climb: vertical speed drops.
    EXPECT_LT(rigid[70].v_W.z() - rigid[30].v_W.z(), (u.thrust / model.total_mass() - model.gravity) * 0.4);
  }
}

TEST(OpenLoop, YawIsWrittenContinuously) {
  Model model;
  model.bare_bodies = {{2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal()}};
  set_payload_mass(model, 0.0);
  ControlInput u{2.0 * model.gravity, Eigen::Vector3d(0, 0, 0.4), Eigen::VectorXd()};
  SimulationOptions options;
  options.duration = 3.0;  // yaw = 1/2 (0.4 / 0.04) t^2 = 45 rad
  const auto s = simulate_open_loop(model, RigidBodyState(), constant_schedule(u), options);
  for (std::size_t i = 1; i < s.size(); ++i) EXPECT_LT(std::abs(s[i].rpy.z() - s[i - 1].rpy.z()), 0.4);
  EXPECT_NEAR(s.back().rpy.z(), 45.0, 1e-7);
}

TEST(OpenLoop, DivergenceStopsWithAClearError) {
  testing::RandomRobots random(15);
  const Model model = random.model(2, true);
  TaskPoint p;
  p.q = Eigen::Vector2d(0.1, 0.2);
  ControlInput u = static_hover_input(model, p.q);
  u.tau_B = {1e7, 0, 0};
  SimulationOptions options;
  options.duration = 5.0;
  try {
    simulate_open_loop(model, hover_state(p), constant_schedule(u), options);
    FAIL() << "expected divergence";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("diverged at t ="), std::string::npos) << e.what();
  }
}

TEST(OpenLoop, ReducedModelReportsTheEulerSingularity) {
  Model model;
  model.bare_bodies = {{2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal()}};
  set_payload_mass(model, 0.0);
  RigidBodyState s;
  s.w_B = {0.0, 3.0, 0.0};  // pitching up at 3 rad/s reaches pi/2 after ~0.52 s
  SimulationOptions options;
  options.duration = 1.0;
  options.plant = PlantModel::Reduced;
  ControlInput u;
  try {
    simulate_open_loop(model, s, constant_schedule(u), options);
    FAIL() << "expected the singularity";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("singularity"), std::string::npos) << e.what();
  }
  options.plant = PlantModel::RigidBody;  // no Euler angles: passes through
  EXPECT_NO_THROW(simulate_open_loop(model, s, constant_schedule(u), options));
}

}  // namespace
}  // namespace amflat
