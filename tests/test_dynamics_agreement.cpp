// The paper's reduced equations against the independent rigid-body model, on random robots
// (k = 0..8, planar and non-planar arms, with and without payload), states and inputs.
#include "amflat/model/hover.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/state_conversion.hpp"
#include "random_models.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

struct Geometry {
  int k;
  bool planar;
};

class DynamicsAgreement : public ::testing::TestWithParam<Geometry> {};

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

TEST_P(DynamicsAgreement, MassMatricesAgree) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(100 + k + (planar ? 50 : 0));
  for (int trial = 0; trial < 20; ++trial) {
    const Model model = random.model(k, planar, trial % 2 ? 0.4 : 0.0);
    const Eigen::VectorXd q = random.vector(k, -3, 3);
    ReducedTerms terms;
    compute_reduced_terms(model, q, terms);
    EXPECT_LT(relative_error(terms.M, rigid_body_mass_matrix(model, q)), 1e-13);
    EXPECT_NEAR(terms.M(0, 0), model.total_mass(), 1e-12);
  }
}

TEST_P(DynamicsAgreement, AccelerationsAgree) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(200 + k + (planar ? 50 : 0));
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Model model = random.model(k, planar, trial % 3 ? 0.0 : 0.7);
    const RigidBodyState s = random.state(k);
    const ControlInput u = random.input(k);
    const RigidBodyAcceleration rigid = rigid_body_forward_dynamics(model, s, u);
    Eigen::VectorXd rigid_x_ddot(6 + k);
    rigid_x_ddot << rigid.dv_B, rigid.dw_B, rigid.ddq;

    ReducedTerms terms;
    compute_reduced_terms(model, s.q, terms);
    const ReducedDerivative reduced = reduced_dynamics(model, terms, reduced_from_rigid(terms, s), u);
    worst = std::max(worst, relative_error(reduced.x_ddot, rigid_x_ddot));
    // The connection recovers the rigid-body velocities from the momenta.
    EXPECT_LT((reduced.twist.sdot_B - s.v_B).norm(), 1e-12);
    EXPECT_LT((reduced.twist.omega_B - s.w_B).norm(), 1e-12);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST_P(DynamicsAgreement, MomentaAreTheSystemMomentum) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(300 + k + (planar ? 50 : 0));
  for (int trial = 0; trial < 10; ++trial) {
    const Model model = random.model(k, planar, 0.3);
    const RigidBodyState s = random.state(k);
    ReducedTerms terms;
    compute_reduced_terms(model, s.q, terms);
    const ReducedState r = reduced_from_rigid(terms, s);
    const SystemMomentum h = system_momentum(model, s);
    // p_e = R_WB p_B is the CoM linear momentum (the flat output); l_B is about the base origin.
    EXPECT_LT((s.R_WB * r.p_B - h.linear_W).norm(), 1e-12 * std::max(1.0, h.linear_W.norm()));
    const Eigen::Vector3d l_W_about_origin = s.R_WB * r.l_B + s.p_WB.cross(h.linear_W);
    EXPECT_LT((l_W_about_origin - h.angular_W).norm(), 1e-12 * std::max(1.0, h.angular_W.norm()));
    // Delta / m_t is the system CoM relative to the base origin.
    const Eigen::Vector3d com = s.p_WB + s.R_WB * terms.Delta_B / terms.total_mass;
    EXPECT_LT((com - system_com_W(model, s)).norm(), 1e-13);
  }
}

TEST_P(DynamicsAgreement, ControlAffineFormReproducesTheDynamics) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(400 + k + (planar ? 50 : 0));
  for (int trial = 0; trial < 10; ++trial) {
    const Model model = random.model(k, planar);
    const RigidBodyState s = random.state(k);
    const ControlInput u = random.input(k);
    ReducedTerms terms;
    compute_reduced_terms(model, s.q, terms);
    const ReducedState r = reduced_from_rigid(terms, s);
    Eigen::VectorXd f;
    Eigen::MatrixXd G;
    reduced_control_affine(model, terms, r, f, G);
    ASSERT_EQ(G.rows(), 9 + 2 * k);
    ASSERT_EQ(G.cols(), 4 + k);
    const Eigen::VectorXd q_dot = reduced_dynamics(model, terms, r, u).q_dot;
    EXPECT_LT(relative_error(f + G * to_paper_input_vector(u), q_dot), 1e-12);
    // Thrust and base moments enter the momenta directly (eq. momenta), not the angles.
    EXPECT_EQ(G(2, k), 1.0);
    EXPECT_EQ(G.block(6, 0, 3 + k, 4 + k).norm(), 0.0);
  }
}

TEST_P(DynamicsAgreement, ShapeRateTermsMatchFiniteDifferencesOfM) {
  const auto [k, planar] = GetParam();
  if (k == 0) GTEST_SKIP() << "no shape variables";
  testing::RandomRobots random(500 + k + (planar ? 50 : 0));
  const Model model = random.model(k, planar, 0.2);
  const Eigen::VectorXd q = random.vector(k, -3, 3);
  const Eigen::VectorXd x_dot = random.vector(6 + k, -2, 2);
  const Eigen::VectorXd eta_dot = x_dot.tail(k);
  const ShapeRateTerms rates = shape_rate_terms(model, q, x_dot);
  ReducedTerms terms, plus, minus;
  compute_reduced_terms(model, q, terms);
  const double h = 1e-6;
  // M_dot x_dot: derivative of M along eta_dot.
  compute_reduced_terms(model, q + h * eta_dot, plus);
  compute_reduced_terms(model, q - h * eta_dot, minus);
  const Eigen::VectorXd M_dot_x_dot_fd = (plus.M - minus.M) / (2 * h) * x_dot;
  EXPECT_LT(relative_error(rates.M_dot_x_dot, M_dot_x_dot_fd), 1e-8);
  for (int j = 0; j < k; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    compute_reduced_terms(model, qp, plus);
    compute_reduced_terms(model, qm, minus);
    const double dK_fd = 0.5 * x_dot.dot((plus.M - minus.M) * x_dot) / (2 * h);
    EXPECT_NEAR(rates.dK_deta[j], dK_fd, 1e-7 * std::max(1.0, std::abs(dK_fd))) << "joint " << j;
    const Eigen::Vector3d fd_delta = (plus.Delta_B - minus.Delta_B) / (2 * h);
    EXPECT_LT((terms.dDelta_deta.col(j) - fd_delta).norm(), 1e-9);
  }
}

TEST_P(DynamicsAgreement, StaticHoverHoldsBothModelsAtRest) {
  const auto [k, planar] = GetParam();
  testing::RandomRobots random(600 + k + (planar ? 50 : 0));
  for (int trial = 0; trial < 10; ++trial) {
    const Model model = random.model(k, planar, trial % 2 ? 0.5 : 0.0);
    RigidBodyState s;
    s.p_WB = random.vector(-1, 1);
    s.R_WB = rotation_from_rpy({0, 0, random.uniform(-3, 3)});
    s.q = random.vector(k, -2.5, 2.5);
    s.dq = Eigen::VectorXd::Zero(k);
    const ControlInput u = static_hover_input(model, s.q);
    EXPECT_NEAR(u.thrust, model.total_mass() * model.gravity, 1e-12);
    // Independent: rigid-body inverse dynamics at rest with zero acceleration.
    RigidBodyAcceleration rest;
    rest.ddq = Eigen::VectorXd::Zero(k);
    EXPECT_LT((rigid_body_inverse_dynamics(model, s, rest) - generalized_force(u)).norm(), 1e-11);
    const RigidBodyAcceleration a = rigid_body_forward_dynamics(model, s, u);
    EXPECT_LT(a.dv_B.norm() + a.dw_B.norm() + a.ddq.norm(), 1e-10);
    ReducedTerms terms;
    compute_reduced_terms(model, s.q, terms);
    EXPECT_LT(reduced_dynamics(model, terms, reduced_from_rigid(terms, s), u).x_ddot.norm(), 1e-10);
    // The hover's terms without the mass matrix: the same sums, to the bit.
    ReducedTerms moment;
    compute_first_moment(model, s.q, moment);
    EXPECT_EQ(moment.Delta_B, terms.Delta_B);
    EXPECT_EQ(moment.dDelta_deta, terms.dDelta_deta);
    EXPECT_EQ(moment.total_mass, terms.total_mass);
  }
}

INSTANTIATE_TEST_SUITE_P(Geometries, DynamicsAgreement,
                         ::testing::Values(Geometry{0, true}, Geometry{1, true}, Geometry{2, true},
                                           Geometry{3, true}, Geometry{6, true}, Geometry{1, false},
                                           Geometry{2, false}, Geometry{3, false}, Geometry{6, false},
                                           Geometry{8, false}),
                         [](const auto& param_info) {
                           return "k" + std::to_string(param_info.param.k) + (param_info.param.planar ? "_planar" : "_spatial");
                         });

}  // namespace
}  // namespace amflat
