// Trajectory optimization: the Hermite parametrization, the NLP's derivatives (against finite
// differences and Ipopt's own checker) and the optimized trajectories' physics, each checked
// independently of the optimizer's code (the flatness map and limits are re-evaluated here).
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/optimization/hermite_basis.hpp"
#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/scene/scene_loader.hpp"

#include "flat_segments.hpp"  // src/optimization: the decision vector's layout
#include "knot_derivatives.hpp"
#include "trajectory_program.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace amflat {
namespace {

Scene paper_scene() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

// The scene's task points as knots: ends and payload changes at rest, every point exact.
std::vector<TrajectoryKnot> task_knots(const Scene& scene) {
  std::vector<TrajectoryKnot> knots;
  auto add = [&](const TaskPoint& p, double payload, bool rest) {
    TrajectoryKnot k;
    k.p_WB = p.xyz_W;
    k.yaw = p.yaw;
    k.q = p.q;
    k.payload = payload;
    k.rest = rest;
    k.exact = true;
    knots.push_back(k);
  };
  double payload = scene.task.payload;
  add(scene.task.start, payload, true);
  for (const TaskPoint& via : scene.task.via) {
    const double next = via.payload.value_or(payload);
    add(via, next, next != payload);
    payload = next;
  }
  add(scene.task.goal, payload, true);
  return knots;
}

TEST(HermiteBasis, EachFunctionHasOneUnitEndDerivative) {
  for (int r : {2, 4}) {
    const HermiteBasis basis(r);
    for (int e = 0; e < 2; ++e)
      for (int j = 0; j <= r; ++j) {
        const Eigen::VectorXd d = basis.derivative(e, j);
        for (int i = 0; i < basis.functions(); ++i)
          EXPECT_NEAR(d[i], i == basis.index(e, j) ? 1.0 : 0.0, 1e-9) << "r " << r << " end " << e << " d " << j;
      }
  }
}

TEST(HermiteBasis, RestToRestMoveIsTheSmoothstep) {
  // H_{1,0} of order 4 is 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9.
  const HermiteBasis basis(4);
  const double expected[10] = {0, 0, 0, 0, 0, 126, -420, 540, -315, 70};
  for (int n = 0; n < 10; ++n) EXPECT_NEAR(basis.coefficients()(basis.index(1, 0), n), expected[n], 1e-8);
}

// A random decision vector on 3 knots for k joints, with a payload jump at knot 1.
std::pair<detail::FlatSegments, Eigen::VectorXd> random_segments(int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> jumps(3, Eigen::Vector3d::Zero());
  jumps[1] = Eigen::Vector3d(0.01, -0.02, -0.03);
  detail::FlatSegments seg(k, jumps);
  Eigen::VectorXd x(seg.variables());
  for (int i = 0; i < x.size(); ++i) x[i] = u(rng);
  for (int s = 0; s < seg.segments(); ++s) x[seg.duration_index(s)] = 1.5 + 0.5 * u(rng);
  return {seg, x};
}

TEST(FlatSegments, JacobianMatchesFiniteDifferences) {
  auto [seg, x] = random_segments(2, 3);
  for (int s = 0; s < seg.segments(); ++s)
    for (double u : {0.0, 0.27, 0.8, 1.0}) {
      Eigen::MatrixXd J;
      seg.evaluate(x.data(), s, u, &J);
      auto flat = [&](const Eigen::VectorXd& xv) {
        const FlatOutputs f = seg.evaluate(xv.data(), s, u);
        Eigen::VectorXd v(18 + 3 * seg.dof());
        for (int n = 0; n < 5; ++n) v.segment(3 * n, 3) = f.c[n];
        for (int n = 0; n < 3; ++n) v[15 + n] = f.yaw[n], v.segment(18 + n * seg.dof(), seg.dof()) = f.eta[n];
        return v;
      };
      for (int l = 0; l < seg.local_variables(); ++l) {
        const int g = seg.global_index(s, l);
        Eigen::VectorXd xp = x, xm = x;
        const double h = 1e-6;
        xp[g] += h;
        xm[g] -= h;
        const Eigen::VectorXd fd = (flat(xp) - flat(xm)) / (2 * h);
        EXPECT_LT((fd - J.col(l)).norm(), 1e-6 * (1.0 + fd.norm())) << "segment " << s << " u " << u << " local " << l;
      }
    }
}

TEST(FlatSegments, PolynomialsAreContinuousAndMatchTheKnots) {
  auto [seg, x] = random_segments(2, 5);
  const PolynomialFlatTrajectory traj = seg.trajectory(x.data(), {0.0, 0.5, 0.5});
  const double t1 = traj.com().knots()[1];
  // C4 in the CoM and C2 in the angles across the knot without a jump; values as in x.
  for (int n = 0; n <= 4; ++n) {
    const Eigen::Vector3d before = traj.com().derivative(0, t1, n), after = traj.com().derivative(1, t1, n);
    const Eigen::Vector3d jump = n == 0 ? Eigen::Vector3d(0.01, -0.02, -0.03) : Eigen::Vector3d::Zero();
    EXPECT_LT((after - before - jump).norm(), 1e-9) << n;
    EXPECT_LT((before - Eigen::Vector3d(x.data() + seg.com_index(1, n, 0))).norm(), 1e-9) << n;
  }
  for (int n = 0; n <= 2; ++n)
    EXPECT_LT((traj.angles().derivative(0, t1, n) - traj.angles().derivative(1, t1, n)).norm(), 1e-9) << n;
  // evaluate() and the monomial form agree inside a segment.
  const FlatOutputs f = seg.evaluate(x.data(), 1, 0.3);
  const double t = t1 + 0.3 * x[seg.duration_index(1)];
  for (int n = 0; n <= 4; ++n) EXPECT_LT((f.c[n] - traj.at(t).c[n]).norm(), 1e-9);
}

// The closed-form cost 1/2 z^T H z of every segment.
double smoothness_cost(const detail::FlatSegments& seg, const Eigen::VectorXd& x, const Eigen::Vector3d& w) {
  double cost = 0.0;
  Eigen::MatrixXd H;
  for (int s = 0; s < seg.segments(); ++s) {
    seg.segment_hessian(s, x[seg.duration_index(s)], w, H, nullptr);
    const Eigen::VectorXd z = seg.segment_knot_values(x.data(), s);
    cost += 0.5 * z.dot(H * z);
  }
  return cost;
}

TEST(FlatSegments, ClosedFormCostMatchesTheMonomialQuadraticForm) {
  // derivative_cost integrates the monomial form exactly (its own cost matrix): an
  // independent derivation of snap and jerk costs, jumps included.
  auto [seg, x] = random_segments(2, 7);
  const PolynomialFlatTrajectory traj = seg.trajectory(x.data(), {0.0, 0.0, 0.0});
  double snap = 0.0, yaw_jerk = derivative_cost(traj.angles(), 0, 3), joint_jerk = 0.0;
  for (int a = 0; a < 3; ++a) snap += derivative_cost(traj.com(), a, 4);
  for (int a = 1; a < 3; ++a) joint_jerk += derivative_cost(traj.angles(), a, 3);
  EXPECT_NEAR(smoothness_cost(seg, x, {1.0, 0.0, 0.0}), snap, 1e-9 * snap);
  EXPECT_NEAR(smoothness_cost(seg, x, {0.0, 1.0, 0.0}), yaw_jerk, 1e-9 * yaw_jerk);
  EXPECT_NEAR(smoothness_cost(seg, x, {0.0, 0.0, 1.0}), joint_jerk, 1e-9 * joint_jerk);
  // dH/dT against a central difference.
  Eigen::MatrixXd H, dH, Hp, Hm;
  const double T = x[seg.duration_index(1)];
  seg.segment_hessian(1, T, {1.0, 2.0, 3.0}, H, &dH);
  seg.segment_hessian(1, T + 1e-6, {1.0, 2.0, 3.0}, Hp, nullptr);
  seg.segment_hessian(1, T - 1e-6, {1.0, 2.0, 3.0}, Hm, nullptr);
  EXPECT_LT(((Hp - Hm) / 2e-6 - dH).norm(), 1e-5 * (1.0 + dH.norm()));
  // d2H/dT2 against a central difference of dH/dT.
  Eigen::MatrixXd d2H, dHp, dHm;
  seg.segment_hessian(1, T, {1.0, 2.0, 3.0}, H, &dH, &d2H);
  seg.segment_hessian(1, T + 1e-6, {1.0, 2.0, 3.0}, Hp, &dHp);
  seg.segment_hessian(1, T - 1e-6, {1.0, 2.0, 3.0}, Hm, &dHm);
  EXPECT_LT(((dHp - dHm) / 2e-6 - d2H).norm(), 1e-5 * (1.0 + d2H.norm()));
  EXPECT_GT(d2H.norm(), 1.0);
}

// The paper's task with a moving knot between the start and the via point, so that knot
// derivatives are solved for.
std::vector<TrajectoryKnot> knots_with_a_moving_one(const Scene& scene) {
  std::vector<TrajectoryKnot> knots = task_knots(scene);
  TrajectoryKnot mid = knots[0];
  mid.p_WB = 0.5 * (knots[0].p_WB + knots[1].p_WB) + Eigen::Vector3d(0.2, -0.1, 0.0);
  mid.yaw = 0.2;
  mid.q = 0.5 * (knots[0].q + knots[1].q);
  mid.rest = false;
  knots.insert(knots.begin() + 1, mid);
  return knots;
}

TEST(KnotDerivatives, SensitivityToTheDurationsMatchesFiniteDifferences) {
  // Two segments, the middle knot moving: F*(T) and dF*/dT against re-solves.
  auto [seg, x] = random_segments(2, 11);
  std::vector<bool> free(seg.variables(), false);
  for (int j = 1; j <= 4; ++j)
    for (int a = 0; a < 3; ++a) free[seg.com_index(1, j, a)] = true;
  for (int j = 1; j <= 2; ++j)
    for (int a = 0; a < 3; ++a) free[seg.angle_index(1, j, a)] = true;
  const Eigen::Vector3d w(1.0, 0.5, 2.0);
  const Eigen::Vector2d T(1.3, 2.1);
  const detail::KnotDerivativeSolution a = detail::solve_knot_derivatives(seg, x, free, T, w);
  ASSERT_TRUE(a.ok);
  // Optimality: the cost's gradient H z with respect to the free derivatives vanishes.
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(seg.variables());
  for (int s = 0; s < 2; ++s) {
    Eigen::MatrixXd H;
    seg.segment_hessian(s, T[s], w, H, nullptr);
    gradient.segment(s * seg.knot_block(), 2 * seg.knot_block()) += H * seg.segment_knot_values(a.x.data(), s);
  }
  for (int i = 0; i < seg.variables(); ++i) {
    if (!free[i]) continue;
    EXPECT_NEAR(gradient[i], 0.0, 1e-8 * (1 + gradient.norm())) << i;
  }
  EXPECT_NEAR(a.cost, smoothness_cost(seg, a.x, w), 1e-9 * a.cost);
  for (int s = 0; s < 2; ++s) {
    Eigen::Vector2d Tp = T, Tm = T;
    Tp[s] += 1e-6;
    Tm[s] -= 1e-6;
    const auto p = detail::solve_knot_derivatives(seg, x, free, Tp, w), m = detail::solve_knot_derivatives(seg, x, free, Tm, w);
    const Eigen::VectorXd fd = (p.x - m.x) / 2e-6;
    EXPECT_LT((fd - a.dx_dp.col(s)).norm(), 1e-5 * (1 + fd.norm())) << s;
    EXPECT_NEAR((p.cost - m.cost) / 2e-6, a.dcost_dp[s], 1e-5 * (1 + std::abs(a.dcost_dp[s]))) << s;
  }
}

TEST(KnotDerivatives, SensitivityToKnotValuesMatchesFiniteDifferences) {
  // The middle knot's CoM as parameters (a via point passed moving): dx/dv and dJ/dv against
  // re-solves with the value moved, the durations held.
  auto [seg, x] = random_segments(2, 12);
  std::vector<bool> free(seg.variables(), false);
  for (int j = 1; j <= 4; ++j)
    for (int a = 0; a < 3; ++a) free[seg.com_index(1, j, a)] = true;
  for (int j = 1; j <= 2; ++j)
    for (int a = 0; a < 3; ++a) free[seg.angle_index(1, j, a)] = true;
  const std::vector<int> values = {seg.com_index(1, 0, 0), seg.com_index(1, 0, 1), seg.com_index(1, 0, 2)};
  const Eigen::Vector3d w(1.0, 0.5, 2.0);
  const Eigen::Vector2d T(1.3, 2.1);
  const detail::KnotDerivativeSolution a = detail::solve_knot_derivatives(seg, x, free, T, w, values);
  ASSERT_TRUE(a.ok);
  ASSERT_EQ(a.dx_dp.cols(), 5);
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[values[j]] += 1e-6;
    xm[values[j]] -= 1e-6;
    const auto p = detail::solve_knot_derivatives(seg, xp, free, T, w, values);
    const auto m = detail::solve_knot_derivatives(seg, xm, free, T, w, values);
    const Eigen::VectorXd fd = (p.x - m.x) / 2e-6;
    EXPECT_LT((fd - a.dx_dp.col(2 + j)).norm(), 1e-6 * (1 + fd.norm())) << j;
    EXPECT_NEAR((p.cost - m.cost) / 2e-6, a.dcost_dp[2 + j], 1e-6 * (1 + std::abs(a.dcost_dp[2 + j]))) << j;
    EXPECT_GT(fd.norm(), 0.1) << j;  // the value does move the free derivatives
  }
}

// The middle knot of random_segments moving, its CoM, yaw and joints as values (a free knot).
struct MovingMiddle {
  std::vector<bool> free;
  std::vector<int> values;
};
MovingMiddle moving_middle(const detail::FlatSegments& seg) {
  MovingMiddle m{std::vector<bool>(seg.variables(), false), {}};
  for (int j = 1; j <= 4; ++j)
    for (int a = 0; a < 3; ++a) m.free[seg.com_index(1, j, a)] = true;
  for (int j = 1; j <= 2; ++j)
    for (int a = 0; a < seg.angles(); ++a) m.free[seg.angle_index(1, j, a)] = true;
  for (int a = 0; a < 3; ++a) m.values.push_back(seg.com_index(1, 0, a));
  for (int a = 0; a < seg.angles(); ++a) m.values.push_back(seg.angle_index(1, 0, a));
  return m;
}

// The smoothness cost minimized over the free derivatives, as a function of the durations and
// values: its exact Hessian (reduced, in closed form) against central differences of its
// gradient, which test_trajectory_optimizer checks against the cost itself above.
TEST(KnotDerivatives, TheReducedHessianMatchesDifferencesOfTheGradient) {
  auto [seg, x] = random_segments(2, 13);
  const MovingMiddle m = moving_middle(seg);
  const Eigen::Vector3d w(1.0, 0.5, 2.0);
  const Eigen::Vector2d T(1.3, 2.1);
  const int N = 2, np = N + static_cast<int>(m.values.size());
  const detail::KnotDerivativeSolution a = detail::solve_knot_derivatives(seg, x, m.free, T, w, m.values, true);
  ASSERT_TRUE(a.ok);
  ASSERT_EQ(a.d2cost_dp2.rows(), np);
  auto gradient = [&](int j, double h) {
    Eigen::VectorXd xh = x;
    Eigen::Vector2d Th = T;
    if (j < N) Th[j] += h;
    else xh[m.values[static_cast<std::size_t>(j - N)]] += h;
    return detail::solve_knot_derivatives(seg, xh, m.free, Th, w, m.values).dcost_dp;
  };
  for (int j = 0; j < np; ++j) {
    const Eigen::VectorXd fd = (gradient(j, 1e-6) - gradient(j, -1e-6)) / 2e-6;
    EXPECT_LT((fd - a.d2cost_dp2.col(j)).norm(), 1e-5 * (1.0 + fd.norm())) << j << "\n" << fd.transpose()
                                                                          << "\n" << a.d2cost_dp2.col(j).transpose();
  }
  // Both duration columns carry the durations' coupling through the free derivatives.
  EXPECT_GT(std::abs(a.d2cost_dp2(0, 1)), 1e-3);
  EXPECT_LT((a.d2cost_dp2 - a.d2cost_dp2.transpose()).norm(), 1e-9 * a.d2cost_dp2.norm());
}

// The trajectory program's objective (smoothness, time, travel) Hessian against central
// differences of its gradient.
TEST(TrajectoryProgram, ObjectiveHessianMatchesDifferencesOfItsGradient) {
  auto [seg, x] = random_segments(2, 14);
  const MovingMiddle m = moving_middle(seg);
  detail::ProgramData data(seg);
  data.values = m.values;
  // The last knot's angles too, so that travel couples two knots' values.
  for (int a = 0; a < seg.angles(); ++a) data.values.push_back(seg.angle_index(2, 0, a));
  data.free = m.free;
  data.x_fixed = x;
  data.smoothness_weights = Eigen::Vector3d(1.0, 0.5, 2.0);
  data.time_weight = 3.0;
  data.travel_weights = Eigen::Vector3d(0.7, 1.1, 0.0);
  const int N = 2, n = N + static_cast<int>(data.values.size());
  data.T_start = Eigen::Vector2d(1.3, 2.1);
  const detail::TrajectoryProgram program(data);
  ASSERT_EQ(program.variables(), n);
  Eigen::VectorXd p(n);
  p.head(N) = data.T_start;
  for (int j = 0; j < n - N; ++j) p[N + j] = x[data.values[static_cast<std::size_t>(j)]] + 0.1 * j;
  Eigen::MatrixXd H;
  ASSERT_TRUE(program.objective_hessian(p, H));
  detail::TrajectoryProgram probe(data);
  auto gradient = [&](const Eigen::VectorXd& at) {
    EXPECT_TRUE(probe.set_point(at.data()));
    return probe.objective_gradient();
  };
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd plus = p, minus = p;
    plus[j] += 1e-6;
    minus[j] -= 1e-6;
    const Eigen::VectorXd fd = (gradient(plus) - gradient(minus)) / 2e-6;
    EXPECT_LT((fd - H.col(j)).norm(), 1e-5 * (1.0 + fd.norm())) << j;
  }
  // The travel terms' share: yaw's value column differs from the smoothness cost's alone.
  const detail::KnotDerivativeSolution smooth =
      detail::solve_knot_derivatives(seg, detail::fixed_with_values(data, p), m.free, p.head(N), data.smoothness_weights,
                                     data.values, true);
  const int yaw1 = N + 3, yaw2 = N + 6;
  EXPECT_NEAR(H(yaw1, yaw1) - smooth.d2cost_dp2(yaw1, yaw1), 2.0 * 2.0 * 0.7, 1e-9);
  EXPECT_NEAR(H(yaw1, yaw2) - smooth.d2cost_dp2(yaw1, yaw2), -2.0 * 0.7, 1e-9);
}

TEST(TrajectoryOptimizer, IpoptDerivativeCheckerFindsNoError) {
  const Scene scene = paper_scene();
  OptimizerOptions o;
  o.derivative_test = true;
  o.max_iterations = 1;
  o.max_refinements = 0;
  o.output_file = std::string(AMFLAT_BINARY_DIR) + "/ipopt_derivative_test.log";
  optimize_trajectory(scene, knots_with_a_moving_one(scene), o);
  std::ifstream in(o.output_file);
  std::stringstream log;
  log << in.rdbuf();
  EXPECT_NE(log.str().find("Starting derivative checker"), std::string::npos);
  EXPECT_NE(log.str().find("No errors detected by derivative checker"), std::string::npos) << log.str().substr(0, 4000);
}

// Independent check of a trajectory: every bound at 0.5 ms through the flatness map, against
// the scene's limits shrunk by the reserve. Returns the smallest margin (>= 0 inside).
// An oracle independent of LimitSet: total tilt from z_B, the reserves written out.
double worst_margin(const Scene& scene, const PolynomialFlatTrajectory& traj, const LimitReserves& reserves) {
  const double reserve = reserves.actuator;
  Model model = make_model(scene);
  const ActuatorLimits& l = scene.robot.limits;
  const double range = l.thrust_max - l.thrust_min;
  double worst = 1e9;
  for (double t = 0.0; t <= traj.end_time(); t += 5e-4) {
    set_payload_mass(model, traj.payload_at(t));
    const FlatnessMap m = flatness_map(model, traj.at(t));
    EXPECT_EQ(m.singularity, Singularity::None);
    worst = std::min(worst, m.thrust - (l.thrust_min + reserve * range));
    worst = std::min(worst, l.thrust_max - reserve * range - m.thrust);
    const double tilt = std::acos(std::clamp(m.R_WB.col(2).dot(Eigen::Vector3d::UnitZ()), -1.0, 1.0));
    worst = std::min(worst, (1 - reserves.tilt) * l.tilt_max - tilt);
    for (int a = 0; a < 3; ++a) worst = std::min(worst, (1 - reserve) * l.base_torque_max[a] - std::abs(m.tau_B[a]));
    for (int j = 0; j < model.dof(); ++j) {
      const JointLimits& jl = scene.robot.arm.links[j].limits;
      worst = std::min(worst, (1 - reserve) * jl.tau_max - std::abs(m.tau_joints[j]));
      worst = std::min({worst, m.q[j] - jl.q_min, jl.q_max - m.q[j], (1 - reserves.joint_rate) * jl.dq_max - std::abs(m.dq[j])});
    }
  }
  return worst;
}

// The SQP and Ipopt solve the same program: the same trajectory to the solvers' tolerances,
// each within every bound (the independent check above), on the task's knots and on knots
// with a moving one.
TEST(TrajectoryOptimizer, TheSqpAndIpoptReachTheSameOptimum) {
  const Scene scene = paper_scene();
  for (const bool moving : {false, true}) {
    const std::vector<TrajectoryKnot> knots = moving ? knots_with_a_moving_one(scene) : task_knots(scene);
    OptimizerOptions sqp, ipopt;
    sqp.solver = "sqp";
    ipopt.solver = "ipopt";
    const OptimizationResult a = optimize_trajectory(scene, knots, sqp);
    const OptimizationResult b = optimize_trajectory(scene, knots, ipopt);
    ASSERT_TRUE(a.converged) << a.status;
    ASSERT_TRUE(b.converged) << b.status;
    EXPECT_EQ(a.solver, "sqp");
    EXPECT_EQ(a.status, "SQP_Solved");
    EXPECT_EQ(b.solver, "ipopt");
    EXPECT_NEAR(a.cost, b.cost, 1e-3 * b.cost) << "moving " << moving;
    EXPECT_NEAR(a.duration, b.duration, 2e-3 * b.duration) << "moving " << moving;
    EXPECT_GE(worst_margin(scene, *a.trajectory, sqp.reserves), -1e-9);
  }
}

TEST(TrajectoryOptimizer, AMovingKnotIsPassedWithContinuousDerivatives) {
  const Scene scene = paper_scene();
  const OptimizerOptions o;
  const std::vector<TrajectoryKnot> knots = knots_with_a_moving_one(scene);
  const OptimizationResult r = optimize_trajectory(scene, knots, o);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_GE(worst_margin(scene, *r.trajectory, o.reserves), -1e-9);
  const double t1 = r.knot_times[1];
  const FlatOutputs at = r.trajectory->at(t1);
  EXPECT_NEAR(at.yaw[0], 0.2, 1e-12);
  EXPECT_GT(at.c[1].norm(), 0.1);  // moving through it
  for (int n = 1; n <= 4; ++n)
    EXPECT_LT((r.trajectory->com().derivative(0, t1, n) - r.trajectory->com().derivative(1, t1, n)).norm(), 1e-7 * (1 + at.c[n].norm())) << n;
}

TEST(TrajectoryOptimizer, PaperTaskIsWithinEveryBoundAndPassesTheKnots) {
  const Scene scene = paper_scene();
  const std::vector<TrajectoryKnot> knots = task_knots(scene);
  const OptimizerOptions o;
  const OptimizationResult r = optimize_trajectory(scene, knots, o);
  ASSERT_TRUE(r.converged) << r.status;
  ASSERT_TRUE(r.trajectory);
  EXPECT_GE(worst_margin(scene, *r.trajectory, o.reserves), -1e-9);
  // Exact passage: the via point's hover CoM (with the parcel from the knot on), and rest there.
  Model model = make_model(scene);
  set_payload_mass(model, 0.5);
  TaskPoint via = scene.task.via[0];
  const FlatOutputs at_via = r.trajectory->at(r.knot_times[1]);
  RigidBodyState hover;
  hover.p_WB = via.xyz_W;
  hover.R_WB = Eigen::AngleAxisd(via.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  hover.q = via.q;
  hover.dq = Eigen::VectorXd::Zero(2);
  EXPECT_LT((at_via.c[0] - system_com_W(model, hover)).norm(), 1e-9);
  EXPECT_NEAR(at_via.yaw[0], via.yaw, 1e-12);
  for (int n = 1; n <= 4; ++n) EXPECT_LT(at_via.c[n].norm(), 1e-9) << n;
  // A 3.5 m and 2.6 m flight: well under the rest-to-rest guess, and not absurdly short.
  EXPECT_LT(r.duration, 8.0);
  EXPECT_GT(r.duration, 2.0);
  EXPECT_EQ(r.trajectory->payload_at(r.knot_times[1] + 1e-6), 0.5);
}

TEST(TrajectoryOptimizer, TighterLimitsGiveSlowerTrajectoriesWithinThem) {
  const Scene scene = paper_scene();
  OptimizerOptions o;
  o.objective = "time";
  const OptimizationResult base = optimize_trajectory(scene, task_knots(scene), o);
  ASSERT_TRUE(base.converged) << base.status;

  Scene tilt = scene;
  tilt.robot.limits.tilt_max = 0.15;
  const OptimizationResult tilted = optimize_trajectory(tilt, task_knots(tilt), o);
  ASSERT_TRUE(tilted.converged) << tilted.status;
  EXPECT_GT(tilted.duration, base.duration + 0.1);
  EXPECT_GE(worst_margin(tilt, *tilted.trajectory, o.reserves), -1e-9);

  Scene torque = scene;
  for (LinkDescription& link : torque.robot.arm.links) link.limits.tau_max = 4.0;
  torque.robot.limits.base_torque_max = Eigen::Vector3d(4.0, 4.0, 0.3);
  const OptimizationResult weak = optimize_trajectory(torque, task_knots(torque), o);
  ASSERT_TRUE(weak.converged) << weak.status;
  EXPECT_GT(weak.duration, base.duration + 0.1);
  EXPECT_GE(worst_margin(torque, *weak.trajectory, o.reserves), -1e-9);
}

TEST(TrajectoryOptimizer, MinimumTimeIsFasterThanTheSmoothObjective) {
  const Scene scene = paper_scene();
  OptimizerOptions smooth, fastest;
  fastest.objective = "time";
  const OptimizationResult a = optimize_trajectory(scene, task_knots(scene), smooth);
  const OptimizationResult b = optimize_trajectory(scene, task_knots(scene), fastest);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_LT(b.duration, a.duration);
  // Minimum time presses a bound: the tightest one has (almost) no slack.
  EXPECT_LT(b.tightest.slack, 1e-3);
  EXPECT_GE(b.tightest.slack, -1e-9);
}

TEST(TrajectoryOptimizer, RejectsIllPosedKnots) {
  const Scene scene = paper_scene();
  std::vector<TrajectoryKnot> knots = task_knots(scene);
  std::vector<TrajectoryKnot> one = {knots.front()};
  EXPECT_THROW(optimize_trajectory(scene, one), std::invalid_argument);
  std::vector<TrajectoryKnot> moving_end = knots;
  moving_end.back().rest = false;
  EXPECT_THROW(optimize_trajectory(scene, moving_end), std::invalid_argument);
  std::vector<TrajectoryKnot> payload_in_flight = knots;
  payload_in_flight[1].rest = false;
  EXPECT_THROW(optimize_trajectory(scene, payload_in_flight), std::invalid_argument);
  std::vector<TrajectoryKnot> joints = knots;
  joints[1].q = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(optimize_trajectory(scene, joints), std::invalid_argument);
  OptimizerOptions bad;
  bad.objective = "fast";
  EXPECT_THROW(optimize_trajectory(scene, knots, bad), std::invalid_argument);
}

}  // namespace
}  // namespace amflat

namespace amflat {
namespace {

// The base origin at time t of a planned trajectory, through the flatness map (an oracle
// apart from the optimizer's equality rows: the trajectory's own polynomials).
Eigen::Vector3d base_origin_at(const Scene& scene, const PolynomialFlatTrajectory& traj, double t, double* speed) {
  Model model = make_model(scene);
  set_payload_mass(model, traj.payload_at(t));
  const FlatnessMap m = flatness_map(model, traj.at(t));
  EXPECT_EQ(m.singularity, Singularity::None);
  if (speed) *speed = m.v_W.norm();
  return m.p_WB;
}

// Via points passed moving: the knot used to pin the CoM of the level hover configuration, so
// the base origin, tilted and at speed, missed the via point by a centimetre. Now the base
// origin itself is held there, exactly, for several via points and speeds.
TEST(TrajectoryOptimizer, ViaPointsPassedMovingAreReachedByTheBaseOriginExactly) {
  Scene scene = paper_scene();
  scene.task.via[0].payload.reset();  // no pick-up: the via point is passed moving
  TaskPoint second = scene.task.via[0];
  second.xyz_W = Eigen::Vector3d(2.2, 1.6, 1.1);
  second.yaw = 0.8;
  second.q = Eigen::Vector2d(-0.8, 0.5);
  scene.task.via.push_back(second);
  for (const std::string objective : {"smooth", "time"}) {
    OptimizerOptions o;
    o.objective = objective;
    const std::vector<TrajectoryKnot> knots = task_knots(scene);
    ASSERT_FALSE(knots[1].rest);
    ASSERT_FALSE(knots[2].rest);
    const OptimizationResult r = optimize_trajectory(scene, knots, o);
    ASSERT_TRUE(r.converged) << r.status;
    EXPECT_GE(worst_margin(scene, *r.trajectory, o.reserves), -1e-9);
    double fastest = 0.0;
    for (int v = 1; v <= 2; ++v) {
      double speed = 0.0;
      const Eigen::Vector3d p = base_origin_at(scene, *r.trajectory, r.knot_times[v], &speed);
      EXPECT_LT((p - knots[v].p_WB).norm(), 1e-6) << objective << " via " << v << ": " << p.transpose();
      const FlatOutputs at = r.trajectory->at(r.knot_times[v]);
      EXPECT_NEAR(at.yaw[0], knots[v].yaw, 1e-12);
      EXPECT_LT((at.eta[0] - knots[v].q).norm(), 1e-12);
      fastest = std::max(fastest, speed);
    }
    EXPECT_GT(fastest, objective == "time" ? 2.0 : 1.0) << objective;  // passed moving, not hovering
  }
}

// `stop: true` makes a via point a hover; a payload change with `stop: false` is bad input.
TEST(TrajectoryOptimizer, AViaPointWithStopIsAHover) {
  std::ifstream file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  std::stringstream content;
  content << file.rdbuf();
  const std::string base = content.str();
  auto with_via = [&](const std::string& via) {
    std::string text = base;
    const std::string old = "{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}";
    text.replace(text.find(old), old.size(), via);
    return text;
  };
  const Scene stop = parse_scene(with_via("{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], stop: true}"), "stop.yaml");
  EXPECT_TRUE(stop.task.via[0].stops(0.0));
  const Scene moving = parse_scene(with_via("{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2]}"), "moving.yaml");
  EXPECT_FALSE(moving.task.via[0].stops(0.0));
  const Scene pick = parse_scene(with_via("{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}"), "pick.yaml");
  EXPECT_TRUE(pick.task.via[0].stops(0.0));
  try {
    parse_scene(with_via("{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5, stop: false}"), "bad.yaml");
    ADD_FAILURE() << "a payload change without a hover was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("task.via[0].stop"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
  }
  try {
    parse_scene(with_via("{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], stop: maybe}"), "bad2.yaml");
    ADD_FAILURE() << "stop: maybe was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("expected true or false"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace amflat
