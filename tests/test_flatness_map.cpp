// The flatness map against the independent rigid-body model, the textbook multirotor, the
// singular set, and its exact derivatives with respect to the flat outputs.
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/sim/plant.hpp"
#include "flat_polynomials.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

ControlInput input_of(const FlatnessMap& m) { return {m.thrust, m.tau_B, m.tau_joints}; }

struct Geometry {
  int k;
  bool planar;
};

class FlatnessMapTest : public ::testing::TestWithParam<Geometry> {};

TEST_P(FlatnessMapTest, StatesAndInputsSatisfyTheRigidBodyEquations) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(700 + k + (planar ? 50 : 0));
  double worst = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const Model model = random.model(k, planar, trial % 2 ? 0.4 : 0.0);
    const FlatnessMap map = flatness_map(model, testing::random_flat_trajectory(random, k).at(random.uniform(0, 1)));
    ASSERT_EQ(map.singularity, Singularity::None);
    const RigidBodyState s = rigid_body_state(map);
    const RigidBodyAcceleration a = rigid_body_acceleration(map);
    // Rigid-body inverse dynamics must need exactly the map's inputs: thrust along z_B only
    // (zero lateral body force: the base is underactuated), the base moments, the joint torques.
    const Eigen::VectorXd needed = rigid_body_inverse_dynamics(model, s, a);
    const Eigen::VectorXd given = generalized_force(input_of(map));
    worst = std::max(worst, (needed - given).norm() / std::max(1.0, given.norm()));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST_P(FlatnessMapTest, OpenLoopInputsReproduceTheFlatOutputs) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(800 + k + (planar ? 50 : 0));
  Model model = random.model(k, planar, 0.3);
  const testing::FlatTrajectory traj = testing::random_flat_trajectory(random, k, 0.3);
  auto plant = make_plant(PlantModel::RigidBody, model, rigid_body_state(flatness_map(model, traj.at(0.0))));
  const double dt = 1e-3;
  double worst_c = 0.0, worst_angles = 0.0;
  for (int i = 1; i <= 1000; ++i) {
    plant->step(dt, [&](double t) { return input_of(flatness_map(model, traj.at(t))); });
    const FlatOutputs want = traj.at(i * dt);
    const RigidBodyState s = plant->state();
    worst_c = std::max(worst_c, (system_com_W(model, s) - want.c[0]).norm() / std::max(1.0, want.c[0].norm()));
    const FlatnessMap map = flatness_map(model, want);
    worst_angles = std::max(worst_angles, (s.R_WB - map.R_WB).norm() + (s.q - want.eta[0]).norm());
  }
  EXPECT_LT(worst_c, 1e-6);
  EXPECT_LT(worst_angles, 1e-6);
}

// The map's outputs in the row order of FlatnessJacobian.
Eigen::VectorXd output_vector(const FlatnessMap& m) {
  const int k = static_cast<int>(m.tau_joints.size());
  Eigen::VectorXd y(24 + k);
  y << m.p_WB, m.rpy, m.v_W, m.a_W, m.w_B, m.dw_B, m.thrust, m.thrust_dot, m.thrust_ddot, m.tau_B, m.tau_joints;
  return y;
}

TEST_P(FlatnessMapTest, JacobianMatchesFiniteDifferences) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(900 + k + (planar ? 50 : 0));
  const Model model = random.model(k, planar, 0.2);
  const FlatOutputs sigma = testing::random_flat_trajectory(random, k).at(0.3);
  const FlatnessJacobian J = flatness_map_with_jacobian(model, sigma);
  const FlatnessMap plain = flatness_map(model, sigma);
  EXPECT_LT((output_vector(J.value) - output_vector(plain)).norm(), 1e-12 * output_vector(plain).norm());
  EXPECT_LT((J.value.R_WB - plain.R_WB).norm(), 1e-15);

  const int n = flat_output_count(k);
  ASSERT_EQ(J.jacobian.cols(), n);
  ASSERT_EQ(J.jacobian.rows(), 24 + k);
  const double h = 1e-6;
  for (int input = 0; input < n; ++input) {
    auto perturbed = [&](double delta) {
      FlatOutputs f = sigma;
      if (input < 15) f.c[input / 3][input % 3] += delta;
      else if (input < 18) f.yaw[input - 15] += delta;
      else f.eta[(input - 18) / k][(input - 18) % k] += delta;
      return output_vector(flatness_map(model, f));
    };
    const Eigen::VectorXd fd = (perturbed(h) - perturbed(-h)) / (2 * h);
    for (int o = 0; o < fd.size(); ++o)
      EXPECT_NEAR(J.jacobian(o, input), fd[o], 1e-6 * std::max(1.0, std::abs(fd[o]))) << "output " << o << " input " << input;
  }
  // (The c and dc columns, filled by invariance rather than differentiated, are among those
  // checked against finite differences above.)
}

// The pose alone (what clearance uses) against the full map's pose and Jacobian rows, which
// go through jets of every derivative: the same numbers from a separate evaluation.
TEST_P(FlatnessMapTest, PoseAloneIsTheMapsPoseWithItsJacobianRows) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(1300 + k + (planar ? 50 : 0));
  for (int trial = 0; trial < 6; ++trial) {
    const Model model = trial % 2 == 0 || k == 0 ? random.model(k, planar, 0.2) : random.general_model(k, 0.2);
    const FlatOutputs sigma = testing::random_flat_trajectory(random, k).at(random.uniform(0, 1));
    const FlatnessJacobian full = flatness_map_with_jacobian(model, sigma);
    const FlatnessJacobian pose = flatness_pose_with_jacobian(model, sigma);
    ASSERT_EQ(full.value.singularity, Singularity::None);
    ASSERT_EQ(pose.value.singularity, Singularity::None);
    EXPECT_LT((pose.value.p_WB - full.value.p_WB).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((pose.value.R_WB - full.value.R_WB).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((pose.value.rpy - full.value.rpy).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(pose.value.q, full.value.q);
    EXPECT_EQ(flatness_pose(model, sigma).p_WB, pose.value.p_WB);
    ASSERT_EQ(pose.jacobian.rows(), full.jacobian.rows());
    ASSERT_EQ(pose.jacobian.cols(), full.jacobian.cols());
    const Eigen::MatrixXd rows = full.jacobian.middleRows(FlatnessJacobian::kPosition, 6);
    EXPECT_LT((pose.jacobian.middleRows(FlatnessJacobian::kPosition, 6) - rows).cwiseAbs().maxCoeff(),
              1e-12 * std::max(1.0, rows.cwiseAbs().maxCoeff()));
    EXPECT_EQ(pose.jacobian.bottomRows(pose.jacobian.rows() - 6).cwiseAbs().maxCoeff(), 0.0);
  }
  // Singular where the map is: free fall.
  FlatOutputs fall = testing::random_flat_trajectory(random, k).at(0.5);
  fall.c[2] = Eigen::Vector3d(0.0, 0.0, -9.81);
  const Model model = random.model(k, planar);
  EXPECT_EQ(flatness_pose_with_jacobian(model, fall).value.singularity, Singularity::FreeFall);
  EXPECT_EQ(flatness_pose(model, fall).singularity, Singularity::FreeFall);
}

INSTANTIATE_TEST_SUITE_P(Geometries, FlatnessMapTest,
                         ::testing::Values(Geometry{0, true}, Geometry{1, true}, Geometry{2, true},
                                           Geometry{3, true}, Geometry{2, false}, Geometry{3, false},
                                           Geometry{6, false}),
                         [](const auto& param_info) {
                           return "k" + std::to_string(param_info.param.k) +
                                  (param_info.param.planar ? "_planar" : "_spatial");
                         });

Model multirotor(double mass) {
  Model model;
  model.bare_bodies = {{mass, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal()}};
  set_payload_mass(model, 0.0);
  return model;
}

FlatOutputs at_rest(const Eigen::Vector3d& c, int k = 0) {
  FlatOutputs f;
  f.c[0] = c;
  for (int d = 1; d < 5; ++d) f.c[d].setZero();
  f.yaw = {0.0, 0.0, 0.0};
  for (auto& e : f.eta) e = Eigen::VectorXd::Zero(k);
  return f;
}

TEST(FlatnessMapMultirotor, HandCheckedThrustAttitudeAndRates) {
  const Model model = multirotor(2.0);
  FlatOutputs f = at_rest({1, 2, 3});
  // Hovering, with a jerk of 0.5 m/s^3 along x and a yaw rate of 0.3 rad/s:
  // T = m g = 19.62 N, T_dot = m z_B . jerk = 0, omega_y = m / T * 0.5 = 0.5 / 9.81, omega_z = 0.3.
  f.c[3] = {0.5, 0.0, 0.0};
  f.yaw[1] = 0.3;
  FlatnessMap m = flatness_map(model, f);
  EXPECT_NEAR(m.thrust, 19.62, 1e-12);
  EXPECT_NEAR(m.thrust_dot, 0.0, 1e-12);
  EXPECT_NEAR(m.w_B.x(), 0.0, 1e-12);
  EXPECT_NEAR(m.w_B.y(), 0.5 / 9.81, 1e-12);
  EXPECT_NEAR(m.w_B.z(), 0.3, 1e-12);
  EXPECT_LT((m.p_WB - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);  // k = 0: the base is the CoM

  // Accelerating at 1 m/s^2 along x: T = m |c_ddot + g e3| = 2 sqrt(1 + 9.81^2), pitch = atan(1 / 9.81).
  f = at_rest({0, 0, 0});
  f.c[2] = {1.0, 0.0, 0.0};
  m = flatness_map(model, f);
  EXPECT_NEAR(m.thrust, 2.0 * std::sqrt(1.0 + 9.81 * 9.81), 1e-12);
  EXPECT_NEAR(m.rpy.y(), std::atan(1.0 / 9.81), 1e-12);
  EXPECT_NEAR(m.rpy.x(), 0.0, 1e-12);
  // Thrust growing with the jerk along z_B: T_dot = m z_B . jerk.
  f.c[3] = {0.0, 0.0, 2.0};
  m = flatness_map(model, f);
  EXPECT_NEAR(m.thrust_dot, 2.0 * 2.0 * 9.81 / std::sqrt(1.0 + 9.81 * 9.81), 1e-12);
}

TEST(FlatnessMapMultirotor, StaticHoverOfAnArmMatchesTheHoverInputs) {
  testing::RandomRobots random(31);
  const Model model = random.model(3, false, 0.5);
  FlatOutputs f = at_rest({0, 0, 1}, 3);
  f.eta[0] = random.vector(3, -1, 1);
  const FlatnessMap m = flatness_map(model, f);
  const ControlInput hover = static_hover_input(model, f.eta[0]);
  EXPECT_NEAR(m.thrust, model.total_mass() * model.gravity, 1e-12);
  EXPECT_LT((m.tau_B - hover.tau_B).norm(), 1e-12);
  EXPECT_LT((m.tau_joints - hover.tau_joints).norm(), 1e-12);
  // The CoM is at c, so the base sits at c - R Delta / m_t.
  EXPECT_LT((system_com_W(model, rigid_body_state(m)) - f.c[0]).norm(), 1e-14);
}

bool all_finite(const FlatnessMap& m) {
  return m.p_WB.allFinite() && m.v_W.allFinite() && m.a_W.allFinite() && m.R_WB.allFinite() && m.rpy.allFinite() &&
         m.w_B.allFinite() && m.dw_B.allFinite() && std::isfinite(m.thrust) && std::isfinite(m.thrust_dot) &&
         std::isfinite(m.thrust_ddot) && m.tau_B.allFinite() && m.tau_joints.allFinite() &&
         std::isfinite(m.margins.thrust) && std::isfinite(m.margins.roll) && std::isfinite(m.margins.pitch);
}

TEST(FlatnessMapSingularities, FreeFallIsReportedNotNaN) {
  const Model model = multirotor(1.5);
  FlatOutputs f = at_rest({0, 0, 1});
  f.c[2] = {0.0, 0.0, -model.gravity};  // c_ddot = -g e3
  const FlatnessMap m = flatness_map(model, f);
  EXPECT_EQ(m.singularity, Singularity::FreeFall);
  EXPECT_EQ(m.margins.thrust, 0.0);
  EXPECT_TRUE(all_finite(m));
}

TEST(FlatnessMapSingularities, RollAtNinetyDegreesIsReportedWithItsMargin) {
  const Model model = multirotor(1.5);
  FlatOutputs f = at_rest({0, 0, 1});
  f.c[2] = {0.0, -5.0, -model.gravity};  // thrust along -y_W with yaw 0: roll = pi/2
  FlatnessMap m = flatness_map(model, f);
  EXPECT_EQ(m.singularity, Singularity::RollPitch);
  EXPECT_NEAR(m.margins.roll, 0.0, 1e-12);
  EXPECT_TRUE(all_finite(m));
  // Close to it the map still works and reports how close it is.
  f.c[2].z() += 0.05;
  m = flatness_map(model, f);
  EXPECT_EQ(m.singularity, Singularity::None);
  EXPECT_NEAR(m.margins.roll, std::atan(0.05 / 5.0), 1e-12);
  EXPECT_NEAR(m.rpy.x(), M_PI / 2 - std::atan(0.05 / 5.0), 1e-12);
  // Thrust pointing downwards: |pitch| beyond pi/2; exactly horizontal: pitch = pi/2.
  f.c[2] = {1.0, 0.0, -model.gravity - 2.0};
  EXPECT_EQ(flatness_map(model, f).singularity, Singularity::RollPitch);
  f.c[2] = {3.0, 0.0, -model.gravity};
  m = flatness_map(model, f);
  EXPECT_EQ(m.singularity, Singularity::RollPitch);
  EXPECT_NEAR(m.margins.pitch, 0.0, 1e-15);
  EXPECT_NEAR(m.margins.roll, M_PI / 2, 1e-15);
  // A margin of 1e-8 rad is resolved, not rounded to zero (it is still inside the threshold).
  f.c[2] = {0.0, -5.0, -model.gravity + 5.0 * 1e-8};
  EXPECT_NEAR(flatness_map(model, f).margins.roll, 1e-8, 1e-15);
}

TEST(FlatnessMapSingularities, TinyThrustIsFreeFall) {
  const Model model = multirotor(1.5);
  FlatOutputs f = at_rest({0, 0, 1});
  f.c[2] = {0.0, 0.0, -model.gravity * (1.0 - 1e-7)};  // T = 1e-7 m g
  const FlatnessMap m = flatness_map(model, f);
  EXPECT_EQ(m.singularity, Singularity::FreeFall);
  EXPECT_NEAR(m.margins.thrust, 1.5 * 9.81 * 1e-7, 1e-12);
}

TEST(FlatnessMapSingularities, OverflowIsReportedNotNaN) {
  testing::RandomRobots random(32);
  const Model model = random.model(2, true);
  FlatOutputs f = at_rest({0, 0, 1}, 2);
  f.c[3] = {1e160, 0.0, 0.0};
  FlatnessMap m = flatness_map(model, f);
  EXPECT_EQ(m.singularity, Singularity::NonFinite);
  EXPECT_TRUE(all_finite(m));
  f = at_rest({0, 0, 1}, 2);
  f.c[2] = {1e200, 0.0, 1e200};  // a 45 degree pitch, but a.a overflows
  EXPECT_EQ(flatness_map(model, f).singularity, Singularity::NonFinite);
  // The Jacobian path flags the same samples, with zero values and derivatives.
  const FlatnessJacobian J = flatness_map_with_jacobian(model, f);
  EXPECT_EQ(J.value.singularity, Singularity::NonFinite);
  EXPECT_TRUE(all_finite(J.value));
  EXPECT_EQ(J.jacobian.norm(), 0.0);
  f = at_rest({0, 0, 1}, 2);
  f.c[2].z() = -model.gravity;
  EXPECT_EQ(flatness_map_with_jacobian(model, f).value.q.norm(), 0.0);  // zeros, as flatness_map
}

}  // namespace
}  // namespace amflat
