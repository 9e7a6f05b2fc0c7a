// The dense QP solver against ALGLIB's minqp (BLEIC) on random strictly convex problems,
// feasible and infeasible, and on hand-checked cases.
#include "amflat/control/dense_qp.hpp"

#include <optimization.h>  // ALGLIB

#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

struct Reference {
  bool ok = false;
  int termination = 0;
  Eigen::VectorXd x;
};

Reference solve_with_alglib(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                            const Eigen::VectorXd& d) {
  const int n = static_cast<int>(g.size()), m = static_cast<int>(d.size());
  alglib::minqpstate state;
  alglib::minqpcreate(n, state);
  alglib::real_2d_array a;
  a.setlength(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = H(i, j);
  alglib::minqpsetquadraticterm(state, a);
  alglib::real_1d_array b, s;
  b.setlength(n);
  s.setlength(n);
  for (int i = 0; i < n; ++i) b(i) = g[i], s(i) = 1.0;
  alglib::minqpsetlinearterm(state, b);
  alglib::minqpsetscale(state, s);
  if (m > 0) {
    alglib::real_2d_array c;
    alglib::integer_1d_array ct;
    c.setlength(m, n + 1);
    ct.setlength(m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) c(i, j) = C(i, j);
      c(i, n) = d[i];
      ct(i) = -1;  // C x <= d
    }
    alglib::minqpsetlc(state, c, ct);
  }
  alglib::minqpsetalgobleic(state, 0.0, 0.0, 1e-12, 0);
  alglib::minqpoptimize(state);
  alglib::real_1d_array x;
  alglib::minqpreport rep;
  alglib::minqpresults(state, x, rep);
  Reference out;
  out.termination = static_cast<int>(rep.terminationtype);
  out.ok = rep.terminationtype > 0;
  out.x.resize(n);
  for (int i = 0; i < n; ++i) out.x[i] = x(i);
  return out;
}

struct RandomQp {
  Eigen::MatrixXd H, C;
  Eigen::VectorXd g, d;
};

RandomQp random_qp(std::mt19937& rng, int n, int m, bool infeasible) {
  std::normal_distribution<double> normal;
  auto random_matrix = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < M.size(); ++i) M(i) = normal(rng);
    return M;
  };
  RandomQp qp;
  const Eigen::MatrixXd A = random_matrix(n, n);
  qp.H = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  qp.g = random_matrix(n, 1) * 3.0;
  // Constraints satisfied at a random point x0 (so feasible), with box rows among them.
  const Eigen::VectorXd x0 = random_matrix(n, 1);
  qp.C = random_matrix(m, n);
  for (int i = 0; i < m && i < n; i += 2) qp.C.row(i) = Eigen::RowVectorXd::Unit(n, i) * (i % 4 ? 1.0 : -1.0);
  qp.d = qp.C * x0 + random_matrix(m, 1).cwiseAbs();
  if (infeasible) {  // add c x <= -1 and -c x <= -1
    const Eigen::RowVectorXd c = random_matrix(1, n);
    qp.C.conservativeResize(m + 2, n);
    qp.d.conservativeResize(m + 2);
    qp.C.row(m) = c;
    qp.C.row(m + 1) = -c;
    qp.d[m] = qp.d[m + 1] = -1.0;
  }
  return qp;
}

TEST(DenseQp, AgreesWithAlglibOnRandomFeasibleProblems) {
  std::mt19937 rng(11);
  int with_active_constraints = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + trial % 11, m = trial % 31;
    const RandomQp qp = random_qp(rng, n, m, false);
    const QpResult ours = solve_dense_qp(qp.H, qp.g, qp.C, qp.d);
    const Reference ref = solve_with_alglib(qp.H, qp.g, qp.C, qp.d);
    ASSERT_EQ(ours.status, QpResult::Status::Optimal) << "trial " << trial;
    ASSERT_TRUE(ref.ok) << "trial " << trial << " ALGLIB termination " << ref.termination;
    EXPECT_LT((ours.x - ref.x).norm(), 1e-6 * std::max(1.0, ref.x.norm())) << "trial " << trial;
    const double f_ref = 0.5 * ref.x.dot(qp.H * ref.x) + qp.g.dot(ref.x);
    EXPECT_LE(ours.objective, f_ref + 1e-9 * std::max(1.0, std::abs(f_ref))) << "trial " << trial;
    if (m > 0) {
      EXPECT_LE((qp.C * ours.x - qp.d).maxCoeff(), 1e-9) << "trial " << trial;
      // KKT: H x + g + C^T mu = 0, mu >= 0, complementary.
      EXPECT_LT((qp.H * ours.x + qp.g + qp.C.transpose() * ours.multipliers).norm(), 1e-8) << "trial " << trial;
      EXPECT_GE(ours.multipliers.minCoeff(), 0.0);
      EXPECT_LT(std::abs(ours.multipliers.dot(qp.C * ours.x - qp.d)), 1e-8) << "trial " << trial;
      with_active_constraints += ours.multipliers.maxCoeff() > 0.0;
    }
  }
  EXPECT_GT(with_active_constraints, 250);  // the constraints matter in most problems
}

TEST(DenseQp, DetectsInfeasibleProblemsAsAlglibDoes) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 11, m = trial % 21;
    const RandomQp qp = random_qp(rng, n, m, true);
    EXPECT_EQ(solve_dense_qp(qp.H, qp.g, qp.C, qp.d).status, QpResult::Status::Infeasible) << "trial " << trial;
    EXPECT_FALSE(solve_with_alglib(qp.H, qp.g, qp.C, qp.d).ok) << "trial " << trial;
  }
}

TEST(DenseQp, HandCheckedBoxProblem) {
  // min (x - 2)^2 + (y + 1)^2 with x <= 1, y >= 0: x = 1, y = 0, multipliers 2 and 2.
  const Eigen::MatrixXd H = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::Vector2d(-4.0, 2.0);
  Eigen::MatrixXd C(2, 2);
  C << 1, 0, 0, -1;
  const QpResult r = solve_dense_qp(H, g, C, Eigen::Vector2d(1.0, 0.0));
  ASSERT_EQ(r.status, QpResult::Status::Optimal);
  EXPECT_NEAR(r.x[0], 1.0, 1e-14);
  EXPECT_NEAR(r.x[1], 0.0, 1e-14);
  EXPECT_NEAR(r.multipliers[0], 2.0, 1e-13);
  EXPECT_NEAR(r.multipliers[1], 2.0, 1e-13);
  EXPECT_EQ(solve_dense_qp(-H, g, C, Eigen::Vector2d(1.0, 0.0)).status, QpResult::Status::NotPositiveDefinite);
}

}  // namespace
}  // namespace amflat

namespace amflat {
namespace {

// Rows are compared in their own units: a constraint written with tiny or huge coefficients
// binds exactly as the same constraint at unit scale.
TEST(DenseQp, RowScaleDoesNotChangeTheSolution) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(2);
  for (double scale : {1e-13, 1e-11, 1.0, 1e11}) {
    // scale (1 - x0) <= 0, i.e. x0 >= 1: the minimizer of |x|^2 is (1, 0).
    Eigen::MatrixXd C(1, 2);
    C << -scale, 0.0;
    Eigen::VectorXd d(1);
    d << -scale;
    const QpResult r = solve_dense_qp(H, g, C, d);
    ASSERT_EQ(r.status, QpResult::Status::Optimal) << scale;
    EXPECT_NEAR(r.x[0], 1.0, 1e-12) << scale;
    EXPECT_NEAR(r.x[1], 0.0, 1e-12) << scale;
    // The multiplier belongs to the row as given: H x + g + C^T lambda = 0.
    EXPECT_NEAR((H * r.x + g + C.transpose() * r.multipliers).norm(), 0.0, 1e-9) << scale;
  }
  // A zero row: 0 <= d holds or fails whatever x is.
  const QpResult ok = solve_dense_qp(H, g, Eigen::MatrixXd::Zero(1, 2), Eigen::VectorXd::Constant(1, 1.0));
  EXPECT_EQ(ok.status, QpResult::Status::Optimal);
  const QpResult bad = solve_dense_qp(H, g, Eigen::MatrixXd::Zero(1, 2), Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_EQ(bad.status, QpResult::Status::Infeasible);
}

}  // namespace
}  // namespace amflat
