// The CLF on the Brunovsky form: structure, CARE, and the decay it guarantees.
#include "amflat/control/clf.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

TEST(Clf, BrunovskyFormFollowsTheErrorLayout) {
  const int k = 2;
  const BrunovskyForm b = brunovsky_form(k);
  ASSERT_EQ(b.F.rows(), 15);
  ASSERT_EQ(b.G.cols(), 6);
  // h = [e1 (0..2), e2 (3..5), e1' (6..8), e2' (9..11), e1'' (12..14)].
  Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(15, 1, 15);
  Eigen::VectorXd mu = Eigen::VectorXd::LinSpaced(6, 101, 106);
  const Eigen::VectorXd dh = b.F * h + b.G * mu;
  EXPECT_EQ(dh.segment<3>(0), h.segment<3>(6));     // e1' from h
  EXPECT_EQ(dh.segment<3>(3), h.segment<3>(9));     // e2'
  EXPECT_EQ(dh.segment<3>(6), h.segment<3>(12));    // e1''
  EXPECT_EQ(dh.segment<3>(9), mu.segment<3>(3));    // e2'' = yaw'', eta'' errors
  EXPECT_EQ(dh.segment<3>(12), mu.segment<3>(0));   // e1''' = p_e^(3) error
}

TEST(Clf, PositionFormAddsTheCoMErrorBelowTheMomentumError) {
  const int k = 1;
  const BrunovskyForm b = brunovsky_form(k, TrackedOutput::Position);
  ASSERT_EQ(b.F.rows(), 16);
  ASSERT_EQ(error_size(k, TrackedOutput::Position), 16);
  // h = [e0 (0..2), e2 (3..4), e0' (5..7), e2' (8..9), e0'' (10..12), e0''' (13..15)].
  Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(16, 1, 16);
  Eigen::VectorXd mu = Eigen::VectorXd::LinSpaced(5, 101, 105);
  const Eigen::VectorXd dh = b.F * h + b.G * mu;
  EXPECT_EQ(dh.segment<3>(0), h.segment<3>(5));
  EXPECT_EQ(dh.segment<2>(3), h.segment<2>(8));
  EXPECT_EQ(dh.segment<3>(5), h.segment<3>(10));
  EXPECT_EQ(dh.segment<2>(8), mu.segment<2>(3));
  EXPECT_EQ(dh.segment<3>(10), h.segment<3>(13));
  EXPECT_EQ(dh.segment<3>(13), mu.segment<3>(0));
  // stack_error puts each derivative where F expects it.
  std::array<Eigen::Vector3d, 4> p;
  for (int j = 0; j < 4; ++j) p[j] = Eigen::Vector3d::Constant(10.0 * j);
  const std::array<YawJointVector, 2> e2 = {YawJointVector::Constant(2, -1.0), YawJointVector::Constant(2, -2.0)};
  const Eigen::VectorXd stacked = stack_error(TrackedOutput::Position, p, e2);
  EXPECT_EQ(Eigen::Vector3d(stacked.segment<3>(10)), p[2]);
  EXPECT_EQ(YawJointVector(stacked.segment<2>(8)), e2[1]);
  EXPECT_EQ(Eigen::Vector3d(stacked.segment<3>(13)), p[3]);
  EXPECT_EQ(stack_error(TrackedOutput::Momentum, p, e2).size(), 13);
}

class ClfRate : public ::testing::TestWithParam<std::tuple<double, TrackedOutput>> {};

TEST_P(ClfRate, TheGuaranteedDecayIsAchievableAndObserved) {
  const double eps = std::get<0>(GetParam());
  const TrackedOutput output = std::get<1>(GetParam());
  const int k = 2;
  ClfOptions options;
  options.epsilon = eps;
  options.output = output;
  const Clf clf = make_clf(k, options);
  ASSERT_TRUE(clf.valid);
  EXPECT_LT(clf.care_residual, 1e-9);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(clf.P).eigenvalues().minCoeff(), 0.0);
  if (eps == 1.0 && output == TrackedOutput::Momentum) {
    EXPECT_NEAR(clf.rate, 0.13, 0.01);  // the paper's slow Q = I rate
  }
  ClfOptions unscaled;
  unscaled.output = output;
  EXPECT_NEAR(clf.rate * eps, make_clf(k, unscaled).rate, 1e-12);

  // mu = -(1/eps) G^T P S h meets LfV + LgV mu <= -rate V at every h ...
  const int n = error_size(k, output);
  std::mt19937 rng(4);
  std::normal_distribution<double> normal;
  const Eigen::VectorXd& s_diag = clf.scaling;
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd h(n);
    for (int i = 0; i < n; ++i) h[i] = normal(rng);
    const ClfTerms t = clf_terms(clf, h);
    const Eigen::VectorXd mu = clf_nominal_feedback(clf, h);
    EXPECT_LE(t.LfV + t.LgV.dot(mu), -clf.rate * t.V * (1.0 - 1e-9)) << "trial " << trial;
  }
  // ... and along the closed loop V decays at least at that rate (RK4 on the linear system).
  Eigen::VectorXd h = Eigen::VectorXd::Ones(n);
  const double V0 = clf_terms(clf, h).V;
  const Eigen::MatrixXd A_cl =
      clf.form.F - (1.0 / eps) * clf.form.G * clf.form.G.transpose() * clf.P * s_diag.asDiagonal();
  const double dt = 1e-3 * eps;
  double t = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::VectorXd k1 = A_cl * h, k2 = A_cl * (h + 0.5 * dt * k1), k3 = A_cl * (h + 0.5 * dt * k2),
                          k4 = A_cl * (h + dt * k3);
    h += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += dt;
    EXPECT_LE(std::log(clf_terms(clf, h).V / V0), -clf.rate * t + 1e-9) << "t = " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Epsilons, ClfRate,
                         ::testing::Combine(::testing::Values(1.0, 0.2, 0.05),
                                            ::testing::Values(TrackedOutput::Momentum, TrackedOutput::Position)));

TEST(Clf, BadOptionsAreRejected) {
  ClfOptions options;
  options.epsilon = 0.0;
  EXPECT_THROW(make_clf(2, options), std::invalid_argument);
  options.epsilon = 1.0;
  options.q_diagonal = Eigen::VectorXd::Ones(3);
  EXPECT_THROW(make_clf(2, options), std::invalid_argument);
}

}  // namespace
}  // namespace amflat
