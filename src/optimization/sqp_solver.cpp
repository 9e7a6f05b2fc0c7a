#include "sqp_solver.hpp"

#include "dense_bfgs.hpp"

#include "amflat/control/dense_qp.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

namespace amflat::detail {

const char* to_string(SqpResult::Status status) {
  switch (status) {
    case SqpResult::Status::Solved: return "SQP_Solved";
    case SqpResult::Status::Stalled: return "SQP_Stalled";
    case SqpResult::Status::IterationLimit: return "SQP_Iteration_Limit";
    case SqpResult::Status::TimeLimit: return "SQP_Time_Limit";
    case SqpResult::Status::LineSearchFailed: return "SQP_Line_Search_Failed";
    case SqpResult::Status::QpFailed: return "SQP_QP_Failed";
    case SqpResult::Status::EvaluationFailed: return "SQP_Evaluation_Failed";
    case SqpResult::Status::Infeasible: return "SQP_Locally_Infeasible";
  }
  return "?";
}

namespace {

constexpr double kArmijo = 1e-4;
constexpr double kMinStep = 1e-8;
constexpr double kSlackPrice = 10.0;
// A penalty this high means the l1 QP kept preferring the slacks iteration after iteration:
// the rows are locally infeasible from here (and the QP's conditioning is going).
constexpr double kMaxPenalty = 1e9;

// The program in its scaling: objective times sf, rows times sg (and their bounds).
struct Scaled {
  double sf = 1.0;
  Eigen::VectorXd sg, lower, upper;     // rows
  Eigen::VectorXd x_lower, x_upper;     // variables (unscaled)
};

struct Iterate {
  Eigen::VectorXd x;
  double F = 0.0;
  Eigen::VectorXd grad_F, G;
  Eigen::MatrixXd J;
  double violation = 0.0;      // sum over rows (the merit's)
  double max_violation = 0.0;  // the largest
};

double row_violation(double value, double lower, double upper) {
  return std::max(0.0, lower - value) + std::max(0.0, value - upper);
}

double total_violation(const Eigen::VectorXd& G, const Scaled& s, double* largest = nullptr) {
  double sum = 0.0, max = 0.0;
  for (Eigen::Index i = 0; i < G.size(); ++i) {
    const double v = row_violation(G[i], s.lower[i], s.upper[i]);
    sum += v;
    max = std::max(max, v);
  }
  if (largest) *largest = max;
  return sum;
}

// The objective and the rows' values at x (the trial points of the line search).
bool evaluate_values(Program& program, const Scaled& s, const Eigen::VectorXd& x, Iterate& it) {
  if (!program.set_point(x.data())) return false;
  const double F = s.sf * program.objective();
  if (!std::isfinite(F) || !program.evaluate_row_values()) return false;
  it.x = x;
  it.F = F;
  it.G = s.sg.cwiseProduct(program.row_values());
  if (!it.G.allFinite()) return false;
  it.violation = total_violation(it.G, s, &it.max_violation);
  return true;
}

// The derivatives too (an accepted point).
bool evaluate(Program& program, const Scaled& s, const Eigen::VectorXd& x, Iterate& it) {
  if (!program.set_point(x.data()) || !program.evaluate_rows()) return false;
  const double F = s.sf * program.objective();
  it.x = x;
  it.F = F;
  it.grad_F = s.sf * program.objective_gradient();
  it.G = s.sg.cwiseProduct(program.row_values());
  it.J = s.sg.asDiagonal() * program.row_jacobian();
  if (!std::isfinite(F) || !it.grad_F.allFinite() || !it.G.allFinite() || !it.J.allFinite()) return false;
  it.violation = total_violation(it.G, s, &it.max_violation);
  return true;
}

// The elastic QP at an iterate, in l1 form: min 1/2 d^T B d + grad_F^T d + rho sum_i (t_i + 1/2 t_i^2)
// over (d, t) with lower_i - t_i <= G_i + J_i d - shift_i <= upper_i + t_i for each row i violated
// at d = 0, the rows met there kept met (no slack), and x + d within the variables' bounds and
// the step's box. It is feasible at d = 0, t = the violations, and it lowers the linearized l1
// violation the merit measures. (One slack for every row instead lowers the largest violation
// and may raise their sum: from a start with many rows violated a little beside one whose
// linearization is inconsistent, as a collision-refinement re-solve's, that gave no descent.)
// shift: a second-order correction's (zero otherwise).
struct QpStep {
  Eigen::VectorXd d;
  Eigen::VectorXd lambda, z_L, z_U;  // row multipliers (upper minus lower) and the bounds'
};

// The QP's matrices, kept from one iteration to the next: at 40 segments its constraint
// matrix is 3 MB, and allocated anew for each QP it came from fresh pages every time (the
// kernel's page faults were a third of BM_OptimizeSegments' 40-segment time).
struct QpScratch {
  Eigen::MatrixXd C, H;
  Eigen::VectorXd b, g;
  DenseQpWorkspace work;
  QpResult result;
};

bool solve_step(const Iterate& it, const Scaled& s, const Eigen::MatrixXd& B, double rho, const Eigen::VectorXd& shift,
                double radius, QpScratch& qp_scratch, QpStep& step) {
  const int n = static_cast<int>(it.x.size()), m = static_cast<int>(it.G.size());
  auto value_of = [&](int k) { return it.G[k] - (shift.size() ? shift[k] : 0.0); };
  // A second-order correction (a shift) takes one slack for every row instead: many rows are
  // violated in the shifted values (the step's curvature), and a slack each made its QP cost
  // several of the step's own (forest_k0: 62 and 73 slacks); its step is a correction of the
  // step's, which already lowered the l1 violation, and the line search judges it.
  const bool one_slack = shift.size() > 0;
  std::vector<int> slack(static_cast<std::size_t>(m), one_slack ? 0 : -1);  // each row's slack, -1: none
  int slacks = one_slack ? 1 : 0;
  for (int k = 0; !one_slack && k < m; ++k)
    if (row_violation(value_of(k), s.lower[k], s.upper[k]) > 0.0) slack[static_cast<std::size_t>(k)] = slacks++;
  // Constraint rows C [d; t] <= b: each finite row bound, each finite variable bound, t >= 0.
  std::vector<int> source;  // 2 i (+1 for a lower bound) for rows, 2 (m + j) (+1) for variables
  source.reserve(static_cast<std::size_t>(2 * (m + n)));
  for (int i = 0; i < m; ++i) {
    if (std::isfinite(s.upper[i])) source.push_back(2 * i);
    if (std::isfinite(s.lower[i])) source.push_back(2 * i + 1);
  }
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(s.x_upper[j]) || std::isfinite(radius)) source.push_back(2 * (m + j));
    if (std::isfinite(s.x_lower[j]) || std::isfinite(radius)) source.push_back(2 * (m + j) + 1);
  }
  const int bounds = static_cast<int>(source.size()), rows = bounds + slacks;
  Eigen::MatrixXd& C = qp_scratch.C;
  Eigen::VectorXd& b = qp_scratch.b;
  C.setZero(rows, n + slacks);
  b.resize(rows);
  for (int r = 0; r < bounds; ++r) {
    const int k = source[static_cast<std::size_t>(r)] / 2;
    const bool lower = source[static_cast<std::size_t>(r)] % 2 == 1;
    const double sign = lower ? -1.0 : 1.0;
    if (k < m) {
      const double value = value_of(k);
      C.row(r).head(n) = sign * it.J.row(k);
      if (const int t = slack[static_cast<std::size_t>(k)]; t >= 0) C(r, n + t) = -1.0;
      b[r] = lower ? value - s.lower[k] : s.upper[k] - value;
    } else {
      const int j = k - m;
      C(r, j) = sign;
      b[r] = std::min(radius, lower ? it.x[j] - s.x_lower[j] : s.x_upper[j] - it.x[j]);
    }
  }
  for (int t = 0; t < slacks; ++t) {
    C(bounds + t, n + t) = -1.0;  // t >= 0
    b[bounds + t] = 0.0;
  }
  Eigen::MatrixXd& H = qp_scratch.H;
  H.setZero(n + slacks, n + slacks);
  H.topLeftCorner(n, n) = B;
  // rho t + 1/2 rho t^2: rho per unit of t where t is small, and the unconstrained minimum at
  // t = -1, not at -rho / eps (a tiny eps there left t with rounding of order 1e-6).
  H.bottomRightCorner(slacks, slacks).diagonal().setConstant(rho);
  Eigen::VectorXd& g = qp_scratch.g;
  g.resize(n + slacks);
  g << it.grad_F, Eigen::VectorXd::Constant(slacks, rho);
  QpResult& qp = qp_scratch.result;
  solve_dense_qp(H, g, C, b, qp_scratch.work, qp);
  if (qp.status != QpResult::Status::Optimal || !qp.x.allFinite()) return false;
  step.d = qp.x.head(n);
  step.lambda = Eigen::VectorXd::Zero(m);
  step.z_L = step.z_U = Eigen::VectorXd::Zero(n);
  for (int r = 0; r < bounds; ++r) {
    const int k = source[static_cast<std::size_t>(r)] / 2;
    const bool lower = source[static_cast<std::size_t>(r)] % 2 == 1;
    const double mu = qp.multipliers[r];
    if (k < m) step.lambda[k] += lower ? -mu : mu;
    else (lower ? step.z_L : step.z_U)[k - m] += mu;
  }
  return true;
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// The rows' scaling and their scaled bounds (again after the rows changed).
void scale_rows(const Program& program, Scaled& s) {
  s.sg = program.row_scaling();
  program.row_bounds(s.lower, s.upper);
  s.lower = s.lower.cwiseProduct(s.sg);
  s.upper = s.upper.cwiseProduct(s.sg);
}

}  // namespace

SqpResult solve_sqp(Program& program, const SqpOptions& options) {
  const double started = cpu_seconds();
  SqpResult result;
  Scaled s;
  s.sf = program.objective_scaling();
  scale_rows(program, s);
  program.variable_bounds(s.x_lower, s.x_upper);
  const int n = program.variables();

  Iterate it;
  if (!evaluate(program, s, program.start().cwiseMax(s.x_lower).cwiseMin(s.x_upper), it)) return result;
  DenseBfgs bfgs;
  const bool warm = options.hessian.rows() == n && options.hessian.allFinite();
  Eigen::MatrixXd H_f;                               // the objective's, scaled
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);   // the rows' curvature (structured)
  bool structured = options.structured && program.objective_hessian(it.x, H_f) && H_f.allFinite();
  if (structured) bfgs.start_definite(s.sf * H_f);
  else if (warm) bfgs.start(options.hessian);
  else bfgs.start(n, it.grad_F.norm() / std::max(1.0, it.x.norm()));
  bool scaled_once = warm || structured;
  double nu = std::max(1.0, options.penalty);  // the merit's penalty
  auto finish = [&](SqpResult::Status status, const QpStep* step) {
    result.status = status;
    result.solution = it.x;
    result.objective = it.F / s.sf;
    double largest = 0.0;
    total_violation(it.G, s, &largest);
    result.infeasibility = largest;
    result.hessian = bfgs.matrix();
    result.penalty = nu;
    if (step && step->lambda.size() == it.G.size()) {
      result.multipliers.lambda = step->lambda.cwiseProduct(s.sg) / s.sf;
      result.multipliers.z_L = step->z_L / s.sf;
      result.multipliers.z_U = step->z_U / s.sf;
    } else {
      result.multipliers.lambda = Eigen::VectorXd::Zero(it.G.size());
      result.multipliers.z_L = result.multipliers.z_U = Eigen::VectorXd::Zero(n);
    }
    return result;
  };

  StallWatch watch(options.acceptable_feasibility);
  int acceptable = 0;
  // The step's box, |d|_inf <= radius: after a cut-back step, twice what was taken, so that
  // the next QP stays where its linearization held; doubled after each full step.
  double radius = std::numeric_limits<double>::infinity();
  QpStep step;
  QpScratch qp_scratch;
  Iterate trial;  // kept across iterations, as the QP's matrices (its Jacobian is as large)
  const Eigen::VectorXd no_shift;
  bool full_step = false;  // the last step was taken whole
  for (result.iterations = 0; result.iterations < options.max_iterations; ++result.iterations) {
    if (cpu_seconds() - started > options.max_time) return finish(SqpResult::Status::TimeLimit, &step);
    // The slacks priced above the merit's penalty, so that the step lowers the violation
    // faster than the merit alone asks; their multipliers then raise the penalty (nu > rho
    // for the step to descend). 10: corridor's re-solves took 63 iterations, 79 at 1.
    const double rho = kSlackPrice * nu;
    if (nu > kMaxPenalty) return finish(SqpResult::Status::Infeasible, &step);
    if (!solve_step(it, s, bfgs.matrix(), rho, no_shift, radius, qp_scratch, step)) {
      // A Hessian gone bad (rounding): one more try from the identity's scale.
      bfgs.start(n, it.grad_F.norm() / std::max(1.0, it.x.norm()));
      structured = false;
      if (!solve_step(it, s, bfgs.matrix(), rho, no_shift, radius, qp_scratch, step))
        return finish(SqpResult::Status::QpFailed, nullptr);
    }
    const Eigen::VectorXd& d = step.d;
    const double stationarity = (bfgs.matrix() * d).lpNorm<Eigen::Infinity>();
    // Solved where feasible and the step's predicted change of f is below tolerance / 1000
    // of it (1e-7 at Ipopt's 1e-4), or stationary to the tolerance.
    const double predicted = std::abs(it.grad_F.dot(d)) + d.dot(bfgs.matrix() * d);
    const bool feasible = it.max_violation <= options.feasibility;
    if (feasible && (stationarity <= options.tolerance || predicted <= 1e-3 * options.tolerance * (1.0 + std::abs(it.F)))) {
      if (!structured) return finish(SqpResult::Status::Solved, &step);
      // The structured matrix's curvature is only as good as its rank-one updates: BFGS
      // confirms the point by the same test as a solve without it.
      structured = false;
    }
    const bool within = it.max_violation <= options.acceptable_feasibility &&
                        predicted <= options.acceptable_change * (1.0 + std::abs(it.F));
    acceptable = within ? acceptable + 1 : 0;
    if (acceptable >= options.acceptable_iterations) return finish(SqpResult::Status::Solved, &step);
    {
      // A slack the step keeps (the row's violation beyond what the step can remove) has the
      // slack's price as its multiplier, which raises the penalty tenfold. Otherwise the
      // multipliers are the rows' own, and the penalty comes down halfway to what they ask
      // (Powell's rule): after elastic steps (a start, or rows the pairs' update added
      // violated at an iterate) it would otherwise stay 10^k too high, and the solve creep
      // along the constraints (a 3-link arm reaching into a niche: 98 iterations to a 6.86 s
      // trajectory, 62 to 4.96 s with the rule).
      const double largest = step.lambda.lpNorm<Eigen::Infinity>(), wanted = 1.1 * largest + 1e-3;
      const bool elastic = largest >= rho * (1.0 - 1e-12);
      nu = elastic ? std::max(nu, wanted) : std::max(wanted, 0.5 * (nu + wanted));
    }
    const double linear_violation = total_violation(it.G + it.J * d, s);
    const double slope = it.grad_F.dot(d) + nu * (linear_violation - it.violation);
    if (!(slope < 0.0)) {
      // No descent for the merit: the linearized violation cannot be lowered (a stationary
      // point of the l1 violation within the step's box). Near a feasible point that is a
      // degenerate linearization, and the point stands (the fine check certifies it).
      if (feasible) return finish(SqpResult::Status::Stalled, &step);
      return finish(SqpResult::Status::Infeasible, &step);
    }
    const double merit = it.F + nu * it.violation;
    bool accepted = false;
    double alpha = 1.0;
    for (; alpha >= kMinStep; alpha *= 0.5) {
      const Eigen::VectorXd x = (it.x + alpha * d).cwiseMax(s.x_lower).cwiseMin(s.x_upper);
      // After a whole step the next one is mostly taken whole too (7 of forest_k0's 11, 17 of
      // forest's 19): its derivatives at once, instead of its values twice.
      const bool at_once = alpha == 1.0 && full_step;
      if (!(at_once ? evaluate(program, s, x, trial) : evaluate_values(program, s, x, trial))) continue;
      if (trial.F + nu * trial.violation <= merit + kArmijo * alpha * slope) {
        accepted = at_once || evaluate(program, s, x, trial);
        if (accepted) break;
        continue;
      }
      if (alpha < 1.0 || trial.violation <= it.violation) continue;
      // A full step rejected for its curvature in the rows (the Maratos effect): one
      // second-order correction, the rows' linearization shifted by what the step saw.
      QpStep corrected;
      const Eigen::VectorXd shift = trial.G - it.G - it.J * d;
      if (!solve_step(it, s, bfgs.matrix(), rho, shift, radius, qp_scratch, corrected)) continue;
      const Eigen::VectorXd x_soc = (it.x + corrected.d).cwiseMax(s.x_lower).cwiseMin(s.x_upper);
      Iterate soc;
      if (evaluate_values(program, s, x_soc, soc) && soc.F + nu * soc.violation <= merit + kArmijo * slope &&
          evaluate(program, s, x_soc, soc)) {
        trial = std::move(soc);
        accepted = true;
        break;
      }
    }
    if (!accepted) return finish(SqpResult::Status::LineSearchFailed, &step);
    full_step = alpha == 1.0;
    const double taken = (trial.x - it.x).lpNorm<Eigen::Infinity>();
    radius = alpha < 1.0 ? std::max(2.0 * taken, 1e-8) : 2.0 * radius;
    const Eigen::VectorXd s_step = trial.x - it.x;
    const Eigen::VectorXd y = (trial.grad_F - it.grad_F) + (trial.J - it.J).transpose() * step.lambda;
    if (s_step.norm() > 1e-14 * std::max(1.0, trial.x.norm())) {
      if (!scaled_once && s_step.dot(y) > 0.0) {
        bfgs.start(n, y.squaredNorm() / s_step.dot(y));  // Shanno-Phua: B's scale from the first step
        scaled_once = true;
      }
      if (structured && program.objective_hessian(trial.x, H_f) && H_f.allFinite()) {
        H_f *= s.sf;
        const Eigen::VectorXd r = (trial.J - it.J).transpose() * step.lambda - A * s_step;
        const double denominator = r.dot(s_step);
        // SR1 skips a step along which its update would blow up (Nocedal and Wright, 6.26).
        if (std::abs(denominator) > 1e-8 * r.norm() * s_step.norm()) A += r * r.transpose() / denominator;
        bfgs.start_definite(H_f + A);
      } else {
        structured = false;
        bfgs.update(s_step, y);
      }
    }
    it = std::move(trial);
    if (options.update_rows && options.update_rows(it.x)) {
      // Another program from here on: its rows' values and derivatives at x, and the watch
      // from scratch (its best point may not be feasible now).
      scale_rows(program, s);
      if (!evaluate(program, s, it.x, it)) return finish(SqpResult::Status::EvaluationFailed, nullptr);
      watch = StallWatch(options.acceptable_feasibility);
    }
    if (!watch.offer(it.x, it.F / s.sf, it.max_violation)) {
      const Eigen::VectorXd best = watch.best();
      if (!evaluate(program, s, best, it)) return finish(SqpResult::Status::EvaluationFailed, &step);
      return finish(SqpResult::Status::Stalled, &step);
    }
  }
  return finish(SqpResult::Status::IterationLimit, &step);
}

}  // namespace amflat::detail
