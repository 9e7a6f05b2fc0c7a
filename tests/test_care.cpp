// The CARE solver: a closed form, the paper's Brunovsky chains, random stabilizable systems.
#include "amflat/control/care.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

bool positive_definite(const Eigen::MatrixXd& P) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff() > 0.0;
}

double max_real_eigenvalue(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M).eigenvalues().real().maxCoeff();
}

// A chain of r integrators.
void chain(int r, Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  A = Eigen::MatrixXd::Zero(r, r);
  A.topRightCorner(r - 1, r - 1).setIdentity();
  B = Eigen::MatrixXd::Zero(r, 1);
  B(r - 1, 0) = 1.0;
}

TEST(Care, DoubleIntegratorClosedForm) {
  // Q = I, R = 1: P = [sqrt(3) 1; 1 sqrt(3)].
  Eigen::MatrixXd A, B;
  chain(2, A, B);
  const CareSolution s = solve_care(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  ASSERT_TRUE(s.converged);
  EXPECT_NEAR(s.P(0, 0), std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(s.P(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(s.P(1, 1), std::sqrt(3.0), 1e-12);
}

TEST(Care, TripleIntegratorChainsOfThePaper) {
  // The paper's decay rate lambda_min(Q) / lambda_max(P) for a triple integrator with Q = I.
  Eigen::MatrixXd A, B;
  chain(3, A, B);
  const CareSolution s = solve_care(A, B, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(1, 1));
  ASSERT_TRUE(s.converged);
  EXPECT_LT(s.residual, 1e-12);
  EXPECT_TRUE(positive_definite(s.P));
  const double rate = 1.0 / Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.P).eigenvalues().maxCoeff();
  EXPECT_NEAR(rate, 0.13, 0.01);
  EXPECT_LT(max_real_eigenvalue(A - B * B.transpose() * s.P), 0.0);
}

TEST(Care, BrunovskyFormOfTheTwoLinkArm) {
  // h = [e1 (3), e2 (3), e1' (3), e2' (3), e1'' (3)] for k = 2: relative degrees 3, 3, 3, 2, 2, 2.
  const int k = 2, n = 11 + 2 * k, m = 4 + k;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n), G = Eigen::MatrixXd::Zero(n, m);
  F.topRightCorner(7 + k, 7 + k).setIdentity();
  G.block(7 + k, 3, 1 + k, 1 + k).setIdentity();  // e2'' = v[3..]
  G.block(8 + 2 * k, 0, 3, 3).setIdentity();      // e1''' = v[0..2]
  const CareSolution s = solve_care(F, G, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(m, m));
  ASSERT_TRUE(s.converged);
  EXPECT_LT(s.residual, 1e-12);
  EXPECT_TRUE(positive_definite(s.P));
  EXPECT_LT(max_real_eigenvalue(F - G * G.transpose() * s.P), 0.0);
}

TEST(Care, RandomStabilizableSystems) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    // Random single-input systems of many states are too ill-conditioned for any double
    // precision solver (residuals ~1e-6 at n = 14); they are kept to n <= 8.
    const int m = 1 + trial % 4, n = m == 1 ? 2 + trial % 7 : 2 + trial % 14;
    Eigen::MatrixXd A(n, n), B(n, m), L(n, n), Rf(m, m);
    for (int i = 0; i < A.size(); ++i) A(i) = normal(rng);
    for (int i = 0; i < B.size(); ++i) B(i) = normal(rng);
    for (int i = 0; i < L.size(); ++i) L(i) = normal(rng);
    for (int i = 0; i < Rf.size(); ++i) Rf(i) = normal(rng);
    const Eigen::MatrixXd Q = L * L.transpose() + 1e-3 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = Rf * Rf.transpose() + 0.1 * Eigen::MatrixXd::Identity(m, m);
    const CareSolution s = solve_care(A, B, Q, R);
    ASSERT_TRUE(s.converged) << "trial " << trial;
    EXPECT_LT(s.residual, 1e-8) << "trial " << trial;
    EXPECT_TRUE(positive_definite(s.P)) << "trial " << trial;
    EXPECT_LT(max_real_eigenvalue(A - B * R.llt().solve(B.transpose()) * s.P), 0.0) << "trial " << trial;
  }
}

TEST(Care, UncontrollableUnstableModeIsReported) {
  // x1' = x1 (unstable, no input), x2' = u: no stabilizing solution exists.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2, 2), B = Eigen::MatrixXd::Zero(2, 1);
  A(0, 0) = 1.0;
  B(1, 0) = 1.0;
  const CareSolution s = solve_care(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  EXPECT_FALSE(s.converged);
}

}  // namespace
}  // namespace amflat
