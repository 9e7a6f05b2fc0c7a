// The inverse flatness map and the dynamic extension (f_v, G_v).
#include "amflat/flatness/dynamic_extension.hpp"
#include "amflat/flatness/inverse_map.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/sim/plant.hpp"
#include "flat_polynomials.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

class FlatnessInverse : public ::testing::TestWithParam<int> {};

TEST_P(FlatnessInverse, InverseOfForwardIsTheIdentity) {
  const int k = GetParam();
  testing::RandomRobots random(1000 + k);
  for (int trial = 0; trial < 20; ++trial) {
    const Model model = random.model(k, trial % 2 == 0, 0.3);
    const FlatOutputs sigma = testing::random_flat_trajectory(random, k).at(random.uniform(0, 1));
    const InverseFlatness inverse =
        inverse_flatness_map(model, extended_state(flatness_map(model, sigma)), sigma.yaw[0] + 0.5);
    ASSERT_EQ(inverse.singularity.kind, Singularity::None);
    const FlatOutputs& back = inverse.sigma;
    for (int d = 0; d < 5; ++d)
      EXPECT_LT((back.c[d] - sigma.c[d]).norm(), 1e-10 * std::max(1.0, sigma.c[d].norm())) << "c derivative " << d;
    EXPECT_NEAR(back.yaw[0], sigma.yaw[0], 1e-10);  // unwrapped against the reference
    EXPECT_NEAR(back.yaw[1], sigma.yaw[1], 1e-10 * std::max(1.0, std::abs(sigma.yaw[1])));
    EXPECT_NEAR(back.yaw[2], sigma.yaw[2], 1e-10 * std::max(1.0, std::abs(sigma.yaw[2])));
    for (int d = 0; d < 3; ++d) EXPECT_LT((back.eta[d] - sigma.eta[d]).norm(), 1e-10);
  }
}

TEST_P(FlatnessInverse, DynamicExtensionGivesTheHighestFlatDerivatives) {
  const int k = GetParam();
  testing::RandomRobots random(1100 + k);
  for (int trial = 0; trial < 20; ++trial) {
    const Model model = random.model(k, trial % 2 == 1, 0.2);
    const FlatOutputs sigma = testing::random_flat_trajectory(random, k).at(random.uniform(0, 1));
    const FlatnessMap m = flatness_map(model, sigma);
    const DynamicExtension de = dynamic_extension(model, extended_state(m).state, m.thrust, m.thrust_dot);
    const Eigen::VectorXd v = de.f_v + de.G_v * extended_input_vector(m.tau_joints, m.thrust_ddot, m.tau_B);
    Eigen::VectorXd expected(4 + k);
    expected << model.total_mass() * sigma.c[4], sigma.yaw[2], sigma.eta[2];
    EXPECT_LT((v - expected).norm(), 1e-9 * std::max(1.0, expected.norm()));
    const Conditioning c = conditioning(de.G_v);
    EXPECT_EQ(c.rank, 4 + k);
    EXPECT_TRUE(std::isfinite(c.condition_number));
  }
}

TEST_P(FlatnessInverse, DynamicExtensionMatchesDerivativesAlongASimulatedMotion) {
  // The rigid-body plant with T(t) = T0 + T_dot0 t + T_ddot t^2 / 2 (T_ddot held), constant
  // moments: finite differences of the simulated flat outputs against f_v + G_v u_de.
  const int k = GetParam();
  testing::RandomRobots random(1200 + k);
  const Model model = random.model(k, false, 0.2);
  TaskPoint p;
  p.xyz_W = {0, 0, 2};
  p.q = random.vector(k, -1, 1);
  const ControlInput hover = static_hover_input(model, p.q);
  const double T0 = hover.thrust, T_dot0 = 2.0, T_ddot = -3.0;
  ControlInput u = hover;
  u.tau_B += Eigen::Vector3d(0.02, -0.03, 0.01);
  u.tau_joints += random.vector(k, -0.05, 0.05);
  auto thrust_at = [&](double t) { return T0 + T_dot0 * t + 0.5 * T_ddot * t * t; };
  auto plant = make_plant(PlantModel::RigidBody, model, hover_state(p));
  const double dt = 1e-3, h = 0.004;
  std::vector<RigidBodyState> states;
  states.push_back(plant->state());
  for (int i = 0; i < 400; ++i) {
    plant->step(dt, [&](double t) { ControlInput x = u; x.thrust = thrust_at(t); return x; });
    states.push_back(plant->state());
  }
  const int step = static_cast<int>(std::lround(h / dt));
  for (int center : {100, 200, 300}) {
    auto p_e = [&](int offset) { return system_momentum(model, states[center + offset * step]).linear_W; };
    auto yaw = [&](int offset) { return rpy_from_rotation(states[center + offset * step].R_WB).z(); };
    auto eta = [&](int offset) { return Eigen::VectorXd(states[center + offset * step].q); };
    Eigen::VectorXd fd(4 + k);
    fd.head<3>() = (p_e(2) - 2.0 * p_e(1) + 2.0 * p_e(-1) - p_e(-2)) / (2.0 * h * h * h);
    fd[3] = (yaw(1) - 2.0 * yaw(0) + yaw(-1)) / (h * h);
    fd.tail(k) = (eta(1) - 2.0 * eta(0) + eta(-1)) / (h * h);
    const double t = center * dt;
    const DynamicExtension de = dynamic_extension(model, states[center], thrust_at(t), T_dot0 + T_ddot * t);
    const Eigen::VectorXd v = de.f_v + de.G_v * extended_input_vector(u.tau_joints, T_ddot, u.tau_B);
    // Per block: p_e^(3) is large, yaw and joint accelerations are small.
    EXPECT_LT((v - fd).head<3>().norm(), 2e-3 * std::max(1.0, v.head<3>().norm())) << "t = " << t;
    EXPECT_NEAR(v[3], fd[3], 2e-3 * std::max(0.1, std::abs(v[3]))) << "t = " << t;
    EXPECT_LT((v - fd).tail(k).norm(), 2e-3 * std::max(0.1, v.tail(k).norm())) << "t = " << t;
    EXPECT_GT(v.norm(), 0.1);  // a non-trivial motion
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, FlatnessInverse, ::testing::Values(0, 1, 2, 3, 6),
                         [](const auto& param_info) { return "k" + std::to_string(param_info.param); });

TEST(DynamicExtension, DecouplingMatrixDegeneratesTowardsPitchNinetyDegrees) {
  testing::RandomRobots random(1300);
  const Model model = random.model(2, true, 0.0);
  RigidBodyState s;
  s.q = Eigen::Vector2d(0.3, -0.4);
  s.dq = Eigen::Vector2d::Zero();
  double previous = 0.0;
  for (double pitch : {0.0, 1.0, 1.5, 1.57}) {
    s.R_WB = rotation_from_rpy({0.0, pitch, 0.0});
    const Conditioning c = conditioning(dynamic_extension(model, s, 30.0, 0.0).G_v);
    EXPECT_GT(c.condition_number, previous);
    previous = c.condition_number;
  }
  EXPECT_GT(previous, 1e3);
  // At the singular set the extension is flagged (zeros, no NaN): pitch or roll at pi/2, T = 0.
  for (const Eigen::Vector3d& rpy : {Eigen::Vector3d(0, M_PI / 2, 0), Eigen::Vector3d(M_PI / 2, 0, 0.3)}) {
    s.R_WB = rotation_from_rpy(rpy);
    const DynamicExtension de = dynamic_extension(model, s, 30.0, 0.0);
    EXPECT_EQ(de.singularity.kind, Singularity::RollPitch);
    EXPECT_TRUE(de.f_v.allFinite() && de.G_v.allFinite());
  }
  s.R_WB.setIdentity();
  EXPECT_EQ(dynamic_extension(model, s, 0.0, 0.0).singularity.kind, Singularity::FreeFall);
}

TEST(InverseFlatness, SingularStatesAreFlagged) {
  testing::RandomRobots random(1400);
  const Model model = random.model(2, true, 0.0);
  ExtendedState x;
  x.state.q = Eigen::Vector2d(0.3, -0.4);
  x.state.dq = Eigen::Vector2d::Zero();
  x.state.w_B = {0.1, 0.2, 0.3};
  x.ddq = Eigen::Vector2d::Zero();
  x.thrust = 30.0;
  x.state.R_WB = rotation_from_rpy({0.0, M_PI / 2, 0.0});
  InverseFlatness inverse = inverse_flatness_map(model, x);
  EXPECT_EQ(inverse.singularity.kind, Singularity::RollPitch);
  EXPECT_TRUE(std::isfinite(inverse.sigma.yaw[1]) && std::isfinite(inverse.sigma.yaw[2]));
  x.state.R_WB.setIdentity();
  x.thrust = 0.0;
  EXPECT_EQ(inverse_flatness_map(model, x).singularity.kind, Singularity::FreeFall);
}

}  // namespace
}  // namespace amflat
