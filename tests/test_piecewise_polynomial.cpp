// Piecewise polynomials and minimum-derivative fits of the flat outputs.
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/flatness/piecewise_polynomial.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

MinimumDerivativeProblem snap_problem(const std::vector<double>& durations, const std::vector<double>& values) {
  MinimumDerivativeProblem p;
  p.durations = durations;
  for (double v : values) p.values_before.push_back(Eigen::VectorXd::Constant(1, v));
  return p;
}

TEST(MinimumDerivative, OneSegmentAtRestIsTheDegreeNineSmoothstep) {
  // Ten conditions on ten coefficients: the only polynomial is x0 + (x1 - x0) s(t / T).
  const PiecewisePolynomial p = minimum_derivative_fit(snap_problem({2.0}, {1.0, 3.0}));
  FlatHoverPoint a, b;
  a.c_W = Eigen::Vector3d::Constant(1.0);
  b.c_W = Eigen::Vector3d::Constant(3.0);
  a.eta = b.eta = Eigen::VectorXd::Zero(0);
  const RestToRestTrajectory reference({{0.0, 2.0, a, b}});
  for (double t : {0.0, 0.3, 1.0, 1.7, 2.0})
    for (int d = 0; d <= 4; ++d) EXPECT_NEAR(p.derivative(t, d)[0], reference.at(t).c[d].x(), 1e-10) << t << " " << d;
}

TEST(MinimumDerivative, OneSegmentMinimumJerkIsTheQuintic) {
  // Jerk cost with rest to the 2nd derivative: the optimum is 10u^3 - 15u^4 + 6u^5 although
  // the degree allows 9 (Euler-Lagrange: x^(6) = 0).
  MinimumDerivativeProblem problem = snap_problem({1.5}, {0.0, 1.0});
  problem.cost_order = 3;
  problem.continuity = problem.rest_order = 2;
  const PiecewisePolynomial p = minimum_derivative_fit(problem);
  for (double t : {0.2, 0.75, 1.3}) {
    const double u = t / 1.5;
    EXPECT_NEAR(p.derivative(t, 0)[0], 10 * std::pow(u, 3) - 15 * std::pow(u, 4) + 6 * std::pow(u, 5), 1e-9);
  }
  EXPECT_NEAR(derivative_cost(p, 0, 3), 720.0 / std::pow(1.5, 5), 1e-6);  // the quintic's jerk integral
}

TEST(MinimumDerivative, ThroughTheValuesContinuousAndOptimalAtTheKnots) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MinimumDerivativeProblem problem;
  problem.durations = {1.2, 0.8, 2.0, 1.5};
  // Rest to the 3rd derivative: the snap problem's natural end conditions, so that the
  // optimum over all C4 functions (piecewise degree 7) lies within degree 9 and its
  // Euler-Lagrange conditions can be checked. (With the 4th derivative also fixed, as the
  // trajectories need for continuous torques at hover, the infinite problem has no minimizer.)
  problem.rest_order = 3;
  for (int i = 0; i <= 4; ++i) problem.values_before.push_back(Eigen::Vector2d(u(rng), u(rng)));
  const PiecewisePolynomial p = minimum_derivative_fit(problem);
  const std::vector<double>& t = p.knots();
  for (int i = 0; i <= 4; ++i) {
    const int s = std::min(i, 3);
    EXPECT_LT((p.derivative(s, t[i], 0) - problem.values_before[i]).norm(), 1e-10) << i;
  }
  for (int d = 1; d <= 3; ++d) {
    EXPECT_LT(p.derivative(0, t[0], d).norm(), 1e-9);
    EXPECT_LT(p.derivative(3, t[4], d).norm(), 1e-9);
  }
  // Inside the segments the optimum is of degree 7 (x^(8) = 0).
  for (int s = 0; s < 4; ++s) EXPECT_LT(p.coefficients(s).rightCols(2).norm(), 1e-6) << s;
  // Imposed: continuity to the 4th derivative. Not imposed but optimal (Euler-Lagrange of
  // the snap cost): continuity of the 5th and 6th as well.
  for (int i = 1; i <= 3; ++i)
    for (int d = 1; d <= 6; ++d) {
      const Eigen::VectorXd left = p.derivative(i - 1, t[i], d), right = p.derivative(i, t[i], d);
      EXPECT_LT((left - right).norm(), 1e-6 * (1.0 + left.norm())) << "knot " << i << " order " << d;
    }
  // Any admissible change costs more: moving an interior value and moving it back.
  const double cost = derivative_cost(p, 0, 4);
  MinimumDerivativeProblem rest = problem;
  rest.rest = {true, true, false, false, true};  // a stop at knot 1: a smaller feasible set
  EXPECT_GT(derivative_cost(minimum_derivative_fit(rest), 0, 4), cost);
}

TEST(MinimumDerivative, APayloadKnotJumpsAtRest) {
  MinimumDerivativeProblem problem = snap_problem({1.0, 1.0}, {0.0, 1.0, 2.0});
  problem.values_after = problem.values_before;
  problem.values_after[1] = Eigen::VectorXd::Constant(1, 1.1);
  EXPECT_THROW(minimum_derivative_fit(problem), std::invalid_argument);  // a jump off rest
  problem.rest = {true, true, true};
  const PiecewisePolynomial p = minimum_derivative_fit(problem);
  EXPECT_NEAR(p.derivative(0, 1.0, 0)[0], 1.0, 1e-12);
  EXPECT_NEAR(p.derivative(1, 1.0, 0)[0], 1.1, 1e-12);
  for (int d = 1; d <= 4; ++d) EXPECT_NEAR(p.derivative(1, 1.0, d)[0], 0.0, 1e-9);
  problem.degree = 7;  // 2 (1 + 4) conditions at a rest segment's ends do not fit in 8 coefficients
  EXPECT_THROW(minimum_derivative_fit(problem), std::invalid_argument);
}

// The paper's task through its via point without stopping there (no payload change in this
// variant) and with the pick-up (a stop): the tracker follows both to the micro.
TEST(MinimumSnapTrajectory, TheTrackerFollowsItThroughThePickUp) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  const RestToRestTrajectory moves = task_rest_to_rest(scene);
  // Knots at the task points, from the rest-to-rest pieces (a move, a dwell, a move).
  const auto& pieces = moves.pieces();
  ASSERT_EQ(pieces.size(), 3u);
  std::vector<FlatKnot> knots(3);
  knots[0] = {pieces[0].from.c_W, pieces[0].from.c_W, pieces[0].from.yaw, pieces[0].from.eta, pieces[0].from.payload, true};
  knots[1] = {pieces[1].from.c_W, pieces[1].to.c_W, pieces[1].from.yaw, pieces[1].from.eta, pieces[1].to.payload, true};
  knots[2] = {pieces[2].to.c_W, pieces[2].to.c_W, pieces[2].to.yaw, pieces[2].to.eta, pieces[2].to.payload, true};
  const std::vector<double> durations = {pieces[0].t1 - pieces[0].t0, pieces[2].t1 - pieces[2].t0};
  const PolynomialFlatTrajectory snap = minimum_snap_trajectory(knots, durations);
  ASSERT_EQ(snap.payload_events().size(), 1u);
  EXPECT_DOUBLE_EQ(snap.payload_events()[0], durations[0]);
  EXPECT_DOUBLE_EQ(snap.payload_at(durations[0]), 0.5);
  EXPECT_DOUBLE_EQ(snap.payload_at(durations[0] - 1e-9), 0.0);
  // The CoM jumps at the pick-up, the base does not (flatness map with each side's payload).
  Model model = make_model(scene);
  const FlatnessMap before = flatness_map(model, snap.at(durations[0] - 1e-12));
  set_payload_mass(model, 0.5);
  const FlatnessMap after = flatness_map(model, snap.at(durations[0]));
  EXPECT_LT((before.p_WB - after.p_WB).norm(), 1e-9);
  EXPECT_GT((snap.at(durations[0] - 1e-12).c[0] - snap.at(durations[0]).c[0]).norm(), 0.01);

  const ClosedLoopResult r = simulate_closed_loop(make_model(scene), snap, default_clf_qp_options(), {});
  EXPECT_TRUE(r.summary.feasible);
  for (const ChannelError& c : r.summary.channels)
    if (c.unit != "kg m/s") {
      EXPECT_LT(c.max, 1e-6) << c.name;
    }

  // Without the stop, the via point is flown through: shorter in time at the same limits
  // is the optimizer's job (issue 6); here, continuity through it to c^(4).
  knots[1].rest = false;
  knots[1].c_after = knots[1].c_before;
  knots[1].payload = 0.0;
  knots[2].payload = 0.0;
  const PolynomialFlatTrajectory through = minimum_snap_trajectory(knots, durations);
  EXPECT_GT(through.at(durations[0]).c[1].norm(), 0.1);  // moving at the via point
  for (int d = 0; d <= 4; ++d)
    EXPECT_LT((through.at(durations[0] - 1e-9).c[d] - through.at(durations[0] + 1e-9).c[d]).norm(), 1e-5) << d;
}

TEST(PiecewisePolynomial, AllDerivativesAtOnceMatchTheMonomialsDifferentiatedByHand) {
  // Random coefficients in normalized time; d^k/dt^k sum a_n u^n = T^-k sum n!/(n-k)! a_n u^(n-k),
  // evaluated here term by term with std::pow, the reference for the one-pass evaluation.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::MatrixXd> coefficients;
  for (int s = 0; s < 3; ++s) coefficients.push_back(Eigen::MatrixXd::NullaryExpr(4, 10, [&] { return u(rng); }));
  const std::vector<double> durations = {0.7, 1.9, 0.35};
  const PiecewisePolynomial p(0.5, durations, coefficients);
  for (int s = 0; s < 3; ++s)
    for (double f : {0.0, 0.13, 0.5, 0.87, 1.0}) {
      const double T = durations[s], t = p.knots()[s] + f * T;
      Eigen::MatrixXd all;
      p.derivatives(s, t, 6, all);
      ASSERT_EQ(all.rows(), 4);
      ASSERT_EQ(all.cols(), 7);
      for (int k = 0; k <= 6; ++k) {
        Eigen::VectorXd reference = Eigen::VectorXd::Zero(4);
        for (int n = k; n <= 9; ++n) {
          double factor = 1.0;
          for (int i = 0; i < k; ++i) factor *= n - i;
          reference += coefficients[s].col(n) * factor * std::pow(f, n - k) / std::pow(T, k);
        }
        EXPECT_LT((all.col(k) - reference).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + reference.norm())) << s << " " << f << " " << k;
        EXPECT_LT((p.derivative(s, t, k) - reference).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + reference.norm()));
      }
    }
}

TEST(PolynomialFlatTrajectory, AtAKnotEachSegmentGivesItsOwnSide) {
  // A payload change: the CoM jumps at the rest knot, and each side evaluates its own segment.
  std::vector<Eigen::MatrixXd> com = {Eigen::MatrixXd::Zero(3, 10), Eigen::MatrixXd::Zero(3, 10)};
  std::vector<Eigen::MatrixXd> angles = {Eigen::MatrixXd::Zero(2, 10), Eigen::MatrixXd::Zero(2, 10)};
  com[0](0, 0) = 1.0;
  com[1](0, 0) = 1.25;
  const PolynomialFlatTrajectory trajectory(PiecewisePolynomial(0.0, {1.0, 2.0}, com),
                                            PiecewisePolynomial(0.0, {1.0, 2.0}, angles), {0.0, 0.5, 0.5});
  EXPECT_EQ(trajectory.at(0, 1.0).c[0].x(), 1.0);
  EXPECT_EQ(trajectory.at(1, 1.0).c[0].x(), 1.25);
  EXPECT_EQ(trajectory.at(1.0).c[0].x(), 1.25);  // the later segment from the knot on
  EXPECT_EQ(trajectory.at(0, 5.0).c[0].x(), 1.0);  // clamped to the segment
}

}  // namespace
}  // namespace amflat
