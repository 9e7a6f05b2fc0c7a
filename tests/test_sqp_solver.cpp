// The dense SQP solver (src/optimization/sqp_solver.hpp) on problems with known solutions,
// beside Ipopt on the same programs (src/optimization/ipopt_program.hpp), and both on the
// trajectory programs of shipped scenes.
#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"

#include "ipopt_program.hpp"  // src/optimization
#include "program.hpp"
#include "sqp_solver.hpp"

#include <coin/IpIpoptApplication.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

namespace amflat {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A small program from closures: f, grad f, g, J.
class ClosureProgram final : public detail::Program {
 public:
  using Vec = Eigen::VectorXd;
  std::function<double(const Vec&)> f;
  std::function<Vec(const Vec&)> grad;
  std::function<Vec(const Vec&)> g;
  std::function<Eigen::MatrixXd(const Vec&)> jac;
  Vec x0, x_lower, x_upper, g_lower, g_upper;

  int variables() const override { return static_cast<int>(x0.size()); }
  int rows() const override { return static_cast<int>(g_lower.size()); }
  Vec start() const override { return x0; }
  void variable_bounds(Vec& lower, Vec& upper) const override { lower = x_lower, upper = x_upper; }
  void row_bounds(Vec& lower, Vec& upper) const override { lower = g_lower, upper = g_upper; }
  bool set_point(const double* p) override {
    x_ = Eigen::Map<const Vec>(p, variables());
    return true;
  }
  double objective() const override { return f(x_); }
  Vec objective_gradient() const override { return grad(x_); }
  bool evaluate_rows() override {
    g_ = g(x_);
    J_ = jac(x_);
    return true;
  }
  const Vec& row_values() const override { return g_; }
  const Eigen::MatrixXd& row_jacobian() const override { return J_; }
  std::function<Eigen::MatrixXd(const Vec&)> hessian;  // of f, or none
  bool objective_hessian(const Vec& p, Eigen::MatrixXd& H) const override {
    if (!hessian) return false;
    H = hessian(p);
    return true;
  }

 private:
  Vec x_, g_;
  Eigen::MatrixXd J_;
};

// Hock-Schittkowski problem 71 (Ipopt's own example): min x1 x4 (x1 + x2 + x3) + x3 with
// x1 x2 x3 x4 >= 25, sum x_i^2 = 40, 1 <= x <= 5, from (1, 5, 5, 1).
ClosureProgram hs071() {
  ClosureProgram p;
  p.f = [](const Eigen::VectorXd& x) { return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]; };
  p.grad = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd d(4);
    d << x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1, x[0] * (x[0] + x[1] + x[2]);
    return d;
  };
  p.g = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd v(2);
    v << x[0] * x[1] * x[2] * x[3], x.squaredNorm();
    return v;
  };
  p.jac = [](const Eigen::VectorXd& x) {
    Eigen::MatrixXd J(2, 4);
    J << x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2], 2 * x.transpose();
    return J;
  };
  p.x0 = Eigen::Vector4d(1, 5, 5, 1);
  p.x_lower = Eigen::Vector4d::Constant(1);
  p.x_upper = Eigen::Vector4d::Constant(5);
  p.g_lower = Eigen::Vector2d(25, 40);
  p.g_upper = Eigen::Vector2d(kInf, 40);
  return p;
}

detail::ProgramMultipliers solve_with_ipopt(detail::Program& program, Eigen::VectorXd& x, bool& solved) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("hessian_approximation", "exact");  // the program's dense BFGS
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-9);
  std::istringstream no_options_file;
  app->Initialize(no_options_file);
  Ipopt::SmartPtr<detail::IpoptProgram> nlp = new detail::IpoptProgram(program, true);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  solved = status == Ipopt::Solve_Succeeded;
  x = nlp->solution();
  return nlp->multipliers();
}

TEST(SqpSolver, SolvesHs071ToItsKnownOptimumAsIpoptDoes) {
  // The optimum from the literature (Hock and Schittkowski 1981; Ipopt's example output, to
  // its tolerances).
  const Eigen::Vector4d x_star(1.0, 4.7429996418092970, 3.8211499817883077, 1.3794082897556983);
  const double f_star = 17.014017145179164;
  ClosureProgram sqp_program = hs071();
  detail::SqpOptions options;
  options.tolerance = 1e-9;
  options.acceptable_change = 1e-14;
  const detail::SqpResult r = detail::solve_sqp(sqp_program, options);
  ASSERT_EQ(r.status, detail::SqpResult::Status::Solved) << detail::to_string(r.status);
  EXPECT_NEAR(r.objective, f_star, 1e-6) << r.solution.transpose();
  EXPECT_LT((r.solution - x_star).lpNorm<Eigen::Infinity>(), 1e-5) << r.solution.transpose();
  EXPECT_LT(r.infeasibility, 1e-8);
  EXPECT_GE(r.solution.prod(), 25.0 - 1e-8);
  EXPECT_NEAR(r.solution.squaredNorm(), 40.0, 1e-8);
  EXPECT_LT(r.iterations, 50);

  ClosureProgram ipopt_program = hs071();
  Eigen::VectorXd x;
  bool solved = false;
  const detail::ProgramMultipliers ipopt = solve_with_ipopt(ipopt_program, x, solved);
  ASSERT_TRUE(solved);
  EXPECT_LT((x - r.solution).lpNorm<Eigen::Infinity>(), 1e-5);
  // The multipliers in Ipopt's convention: the product row at its lower bound (< 0), the
  // sphere's equality, x1 at its lower bound.
  EXPECT_NEAR(r.multipliers.lambda[0], ipopt.lambda[0], 1e-4);
  EXPECT_NEAR(r.multipliers.lambda[1], ipopt.lambda[1], 1e-4);
  EXPECT_LT(r.multipliers.lambda[0], 0.0);
  EXPECT_NEAR(r.multipliers.z_L[0], ipopt.z_L[0], 1e-4);
  EXPECT_GT(r.multipliers.z_L[0], 0.5);
  // Stationarity of the Lagrangian at the SQP's own point, with its own multipliers.
  sqp_program.set_point(r.solution.data());
  sqp_program.evaluate_rows();
  const Eigen::VectorXd stationarity = sqp_program.objective_gradient() +
                                       sqp_program.row_jacobian().transpose() * r.multipliers.lambda -
                                       r.multipliers.z_L + r.multipliers.z_U;
  EXPECT_LT(stationarity.lpNorm<Eigen::Infinity>(), 1e-5) << stationarity.transpose();
}

// The structured Hessian (the objective's exact one, the rows' curvature by SR1) reaches the
// same optimum and multipliers, in fewer iterations than BFGS from the identity; a program
// without an objective Hessian is solved as before.
TEST(SqpSolver, TheStructuredHessianReachesHs071sOptimumInFewerIterations) {
  const Eigen::Vector4d x_star(1.0, 4.7429996418092970, 3.8211499817883077, 1.3794082897556983);
  detail::SqpOptions options;
  options.tolerance = 1e-9;
  options.acceptable_change = 1e-14;
  ClosureProgram plain = hs071();
  const detail::SqpResult bfgs = detail::solve_sqp(plain, options);
  ClosureProgram exact = hs071();
  exact.hessian = [](const Eigen::VectorXd& x) {
    Eigen::Matrix4d H;
    H << 2 * x[3], x[3], x[3], 2 * x[0] + x[1] + x[2],  //
        x[3], 0, 0, x[0],                              //
        x[3], 0, 0, x[0],                              //
        2 * x[0] + x[1] + x[2], x[0], x[0], 0;
    return Eigen::MatrixXd(H);
  };
  const detail::SqpResult structured = detail::solve_sqp(exact, options);
  // At 1e-9 the last steps are rounding: a point where no step descends stands (stalled).
  ASSERT_TRUE(structured.status == detail::SqpResult::Status::Solved ||
              structured.status == detail::SqpResult::Status::Stalled)
      << detail::to_string(structured.status);
  ASSERT_EQ(bfgs.status, detail::SqpResult::Status::Solved);
  EXPECT_LT((structured.solution - x_star).lpNorm<Eigen::Infinity>(), 1e-5) << structured.solution.transpose();
  EXPECT_LT((structured.multipliers.lambda - bfgs.multipliers.lambda).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT(structured.iterations, bfgs.iterations);
  // Switched off, the same program takes BFGS's path exactly.
  options.structured = false;
  ClosureProgram off = exact;
  const detail::SqpResult unstructured = detail::solve_sqp(off, options);
  EXPECT_EQ(unstructured.iterations, bfgs.iterations);
  EXPECT_EQ(unstructured.solution, bfgs.solution);
}

// min (x1 - 2)^2 + (x2 - 1)^2 on the unit circle, from the origin, where the circle's
// linearization 0 d = 1 has no solution: the elastic QP must take the first steps.
// min |x - target|^2 with the row x^2 + y^2 in [1, upper], from the origin, where its
// linearization 0 d = 1 has no solution.
ClosureProgram circle_program(const Eigen::Vector2d& target, double upper) {
  ClosureProgram p;
  p.f = [target](const Eigen::VectorXd& x) { return (x - target).squaredNorm(); };
  p.grad = [target](const Eigen::VectorXd& x) { return Eigen::VectorXd(2 * (x - target)); };
  p.g = [](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, x.squaredNorm()); };
  p.jac = [](const Eigen::VectorXd& x) { return Eigen::MatrixXd(2 * x.transpose()); };
  p.x0 = Eigen::Vector2d::Zero();
  p.x_lower = Eigen::Vector2d::Constant(-kInf);
  p.x_upper = Eigen::Vector2d::Constant(kInf);
  p.g_lower = Eigen::VectorXd::Ones(1);
  p.g_upper = Eigen::VectorXd::Constant(1, upper);
  return p;
}

TEST(SqpSolver, AnInconsistentLinearizationAtTheStartIsLeftByTheElasticStep) {
  ClosureProgram p = circle_program({2, 1}, 1.0);
  detail::SqpOptions options;
  options.tolerance = 1e-9;
  const detail::SqpResult r = detail::solve_sqp(p, options);
  ASSERT_EQ(r.status, detail::SqpResult::Status::Solved) << detail::to_string(r.status);
  const Eigen::Vector2d x_star = Eigen::Vector2d(2, 1) / std::sqrt(5.0);
  EXPECT_LT((r.solution - x_star).norm(), 1e-6) << r.solution.transpose();
  EXPECT_NEAR(r.objective, std::pow(std::sqrt(5.0) - 1.0, 2), 1e-9);
}

// The penalty an elastic step raised (the linearization of x^2 + y^2 >= 1 is inconsistent at
// the origin: its slack's multiplier is the slack's price, ten times the penalty) comes down
// once the steps are no longer elastic (Powell's rule: halfway to what the multipliers ask),
// here to the inactive row's zero. Kept at its peak, it weighs the violation of every later
// trial point 10^k too much after k elastic steps (a solve whose pairs' update adds rows
// violated at the iterate: a long detour, far more iterations).
TEST(SqpSolver, ThePenaltyAnElasticStepRaisedComesDownAfterIt) {
  ClosureProgram p = circle_program({3, 0.5}, kInf);
  detail::SqpOptions options;
  options.tolerance = 1e-9;
  const detail::SqpResult r = detail::solve_sqp(p, options);
  ASSERT_EQ(r.status, detail::SqpResult::Status::Solved) << detail::to_string(r.status);
  EXPECT_LT((r.solution - Eigen::Vector2d(3, 0.5)).norm(), 1e-6) << r.solution.transpose();
  // The elastic step's multiplier asked 1.1 * 10 * (1 + 1) = 22 (one slack of 1); the two
  // steps after it halve that.
  EXPECT_LT(r.penalty, 6.0);
}

// The circle's linearization at the origin is inconsistent (0 d = 1), and twenty rows
// x1 >= 0.01 j / 20 are violated a little there while the objective pulls x1 negative: one
// slack relaxing every row by the circle's 1 lets the step raise their violations to about 1
// each, with no descent for the l1 merit (a collision-refinement re-solve's start: many
// clearance rows violated a little). Each violated row its own slack gives one.
TEST(SqpSolver, ManyRowsViolatedALittleBesideAnInconsistentOneAreLeftWithDescent) {
  constexpr int kRows = 20;
  ClosureProgram p;
  p.f = [](const Eigen::VectorXd& x) { return std::pow(x[0] + 2, 2) + std::pow(x[1] - 1, 2); };
  p.grad = [](const Eigen::VectorXd& x) { return Eigen::Vector2d(2 * (x[0] + 2), 2 * (x[1] - 1)).eval(); };
  p.g = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd g(kRows + 1);
    g[0] = x.squaredNorm();
    g.tail(kRows).setConstant(x[0]);
    return g;
  };
  p.jac = [](const Eigen::VectorXd& x) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(kRows + 1, 2);
    J.row(0) = 2 * x.transpose();
    J.col(0).tail(kRows).setOnes();
    return J;
  };
  p.x0 = Eigen::Vector2d::Zero();
  p.x_lower = Eigen::Vector2d::Constant(-kInf);
  p.x_upper = Eigen::Vector2d::Constant(kInf);
  p.g_lower = Eigen::VectorXd(kRows + 1);
  p.g_upper = Eigen::VectorXd::Constant(kRows + 1, kInf);
  p.g_lower[0] = p.g_upper[0] = 1.0;
  for (int j = 1; j <= kRows; ++j) p.g_lower[j] = 0.01 * j / kRows;
  detail::SqpOptions options;
  options.tolerance = 1e-9;
  options.structured = false;
  const detail::SqpResult r = detail::solve_sqp(p, options);
  ASSERT_EQ(r.status, detail::SqpResult::Status::Solved) << detail::to_string(r.status);
  const Eigen::Vector2d x_star(0.01, std::sqrt(1.0 - 1e-4));
  EXPECT_LT((r.solution - x_star).norm(), 1e-6) << r.solution.transpose();
  EXPECT_LT(r.infeasibility, 1e-8);
}

// Rows that contradict each other (x >= 1 and x <= 0): a verdict, not a point called solved.
TEST(SqpSolver, ContradictoryRowsAreNotSolved) {
  ClosureProgram p;
  p.f = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
  p.grad = [](const Eigen::VectorXd& x) { return Eigen::VectorXd(2 * x); };
  p.g = [](const Eigen::VectorXd& x) { return Eigen::Vector2d(x[0], x[0]).eval(); };
  p.jac = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Ones(2, 1); };
  p.x0 = Eigen::VectorXd::Constant(1, 0.5);
  p.x_lower = Eigen::VectorXd::Constant(1, -10);
  p.x_upper = Eigen::VectorXd::Constant(1, 10);
  p.g_lower = Eigen::Vector2d(1, -kInf);
  p.g_upper = Eigen::Vector2d(kInf, 0);
  const detail::SqpResult r = detail::solve_sqp(p);
  EXPECT_NE(r.status, detail::SqpResult::Status::Solved);
  EXPECT_NE(r.status, detail::SqpResult::Status::Stalled);
  EXPECT_GT(r.infeasibility, 0.4);  // at best halfway: 0.5 beyond one bound or the other
}

// The variables' bounds hold at every iterate: a minimum outside them is met on the bound.
TEST(SqpSolver, TheMinimumBeyondAVariableBoundIsMetOnTheBound) {
  ClosureProgram p;
  p.f = [](const Eigen::VectorXd& x) { return std::pow(x[0] - 3, 2) + std::pow(x[1] + 1, 4); };
  p.grad = [](const Eigen::VectorXd& x) { return Eigen::Vector2d(2 * (x[0] - 3), 4 * std::pow(x[1] + 1, 3)).eval(); };
  p.g = [](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, x[0] + x[1]); };
  p.jac = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Ones(1, 2); };
  p.x0 = Eigen::Vector2d(0, 0);
  p.x_lower = Eigen::Vector2d(-5, -0.5);
  p.x_upper = Eigen::Vector2d(2, 5);
  p.g_lower = Eigen::VectorXd::Constant(1, -kInf);
  p.g_upper = Eigen::VectorXd::Constant(1, 10);
  const detail::SqpResult r = detail::solve_sqp(p);
  ASSERT_EQ(r.status, detail::SqpResult::Status::Solved) << detail::to_string(r.status);
  EXPECT_NEAR(r.solution[0], 2.0, 1e-12);
  EXPECT_NEAR(r.solution[1], -0.5, 1e-12);
  EXPECT_NEAR(r.multipliers.z_U[0], 2.0, 1e-6);   // -df/dx1 at the upper bound
  EXPECT_NEAR(r.multipliers.z_L[1], 0.5, 1e-6);   // df/dx2 = 4 (0.5)^3 at the lower bound
}

// A row that appears at an iterate (update_rows: the clearance pairs a Verlet list picks up
// where the iterates moved): the solve goes on from there and meets it, with its multiplier.
// min (x0 - 3)^2 + x1^2; the row x0 + x1 <= 1 appears once x0 > 0.5: optimum (2, -1), lambda 2.
TEST(SqpSolver, ARowAddedAtAnIterateIsMetFromThere) {
  auto program = [] {
    ClosureProgram p;
    p.f = [](const Eigen::VectorXd& x) { return std::pow(x[0] - 3, 2) + x[1] * x[1]; };
    p.grad = [](const Eigen::VectorXd& x) { return Eigen::Vector2d(2 * (x[0] - 3), 2 * x[1]).eval(); };
    // One row from the start, never active: x1 >= -10.
    p.g = [](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, x[1]); };
    p.jac = [](const Eigen::VectorXd&) { return Eigen::RowVector2d(0, 1).eval(); };
    p.x0 = Eigen::Vector2d(0, 1);
    p.x_lower = Eigen::Vector2d::Constant(-10);
    p.x_upper = Eigen::Vector2d::Constant(10);
    p.g_lower = Eigen::VectorXd::Constant(1, -10);
    p.g_upper = Eigen::VectorXd::Constant(1, kInf);
    return p;
  };
  ClosureProgram fixed = program();
  const detail::SqpResult without = detail::solve_sqp(fixed);
  ASSERT_EQ(without.status, detail::SqpResult::Status::Solved) << detail::to_string(without.status);
  EXPECT_NEAR(without.solution[0], 3.0, 1e-6);

  ClosureProgram p = program();
  detail::SqpOptions options;
  int calls = 0;
  Eigen::VectorXd added_at;
  options.update_rows = [&](const Eigen::VectorXd& x) {
    ++calls;
    if (added_at.size() > 0 || x[0] <= 0.5) return false;
    added_at = x;
    p.g = [](const Eigen::VectorXd& y) { return Eigen::Vector2d(y[1], y[0] + y[1]).eval(); };
    p.jac = [](const Eigen::VectorXd&) { return (Eigen::MatrixXd(2, 2) << 0, 1, 1, 1).finished(); };
    p.g_lower = Eigen::Vector2d(-10, -kInf);
    p.g_upper = Eigen::Vector2d(kInf, 1);
    return true;
  };
  const detail::SqpResult r = detail::solve_sqp(p, options);
  ASSERT_EQ(r.status, detail::SqpResult::Status::Solved) << detail::to_string(r.status);
  ASSERT_EQ(added_at.size(), 2);  // mid-solve, at an iterate beyond the start
  EXPECT_GT(added_at[0], 0.5);
  EXPECT_GT(calls, 1);
  EXPECT_NEAR(r.solution[0], 2.0, 1e-6);
  EXPECT_NEAR(r.solution[1], -1.0, 1e-6);
  ASSERT_EQ(r.multipliers.lambda.size(), 2);
  EXPECT_NEAR(r.multipliers.lambda[1], 2.0, 1e-4);  // grad f + J^T lambda = 0
  EXPECT_NEAR(r.multipliers.lambda[0], 0.0, 1e-9);
}

// Whole plans with the real motion's clearance rows (smooth minima of FCL separations): the
// SQP alone and Ipopt alone reach trajectories of the same duration, both clear and within
// every limit by the audit.
TEST(SqpSolver, PlansWithClearanceRowsAgreeWithIpopts) {
  for (const char* name : {"window_fold", "forest"}) {
    const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name + ".yaml");
    PlanOptions options;
    options.track = false;
    options.optimizer.solver = "sqp";
    const PlanResult sqp = plan_trajectory(scene, options);
    options.optimizer.solver = "ipopt";
    const PlanResult ipopt = plan_trajectory(scene, options);
    ASSERT_TRUE(sqp.feasible) << name << ": " << sqp.failure;
    ASSERT_TRUE(ipopt.feasible) << name << ": " << ipopt.failure;
    EXPECT_EQ(sqp.optimization.solver, "sqp");
    EXPECT_TRUE(sqp.fallback.empty()) << sqp.fallback;
    EXPECT_TRUE(sqp.audit->within_limits && sqp.audit->collision_free) << name;
    EXPECT_NEAR(sqp.optimization.duration, ipopt.optimization.duration, 0.01 * ipopt.optimization.duration) << name;
  }
}

}  // namespace
}  // namespace amflat
