// A dense SQP solver for the trajectory program (internal): the second solver beside Ipopt.
//
// The program has few variables (the durations and the free knots' values, 3 to ~60) and many
// rows (every limit at every collocation point). Each iteration here solves one dense QP in
// the variables (Goldfarb-Idnani, control/dense_qp.hpp), whose cost grows with rows x
// variables^2, on a dense damped-BFGS Hessian; Ipopt instead factorizes the sparse KKT system
// of rows + variables with MUMPS several times per iteration. The QP is elastic in l1 form:
// each row violated at the iterate gets its own slack (the rows met stay met), so it is always
// feasible and its step lowers the linearized l1 violation where the linearization cannot
// remove it. Steps are accepted by
// an Armijo line search on the l1 exact penalty f + nu sum(violations), all in the program's
// scaling (objective_scaling, row_scaling).
#pragma once

#include "stall_watch.hpp"
#include "program.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>

namespace amflat::detail {

struct SqpOptions {
  int max_iterations = 300;
  double tolerance = 1e-4;    // on the scaled stationarity, |B d|_inf (Ipopt's tol)
  double feasibility = 1e-6;  // largest scaled row violation accepted at a solution
  // Solved as well after `acceptable_iterations` iterations in a row within these (Ipopt's
  // acceptable level): rows clearing flat faces are not differentiable everywhere, and there
  // the iterates circle within rounding of the optimum (the fine check certifies the result).
  double acceptable_feasibility = 1e-5;
  double acceptable_change = 1e-5;  // the step's predicted change of f, relative
  int acceptable_iterations = 10;
  double max_time = 30.0;     // s of CPU
  // A re-solve of the same variables with rows added (refinement) starts from the last
  // solve's Hessian approximation and penalty; empty / 0: the scaled identity and 1.
  Eigen::MatrixXd hessian;
  double penalty = 0.0;
  // A cold solve of a program that gives its objective's Hessian (Program::objective_hessian)
  // uses B = H_f + A, made definite at each iterate: H_f exact, A the rows' curvature
  // (sum lambda_i grad^2 g_i) by symmetric rank-one updates, which may be indefinite (a row
  // curving away, as a clearance around an obstacle, offsets the objective's curvature). Once
  // that converges, damped BFGS from that matrix finishes the solve. false: damped BFGS from
  // a scaled identity throughout.
  bool structured = true;
  // Called at each accepted iterate, where the program's rows depend on the iterate (the
  // clearance rows' pairs, from a broad phase at the poses where they were picked): brings
  // them up to date at x and returns true when the rows changed (their number, bounds and
  // scaling may differ; the program's evaluations at x are then stale). The solve goes on
  // from x with its Hessian and penalty, as TrajOpt's SQP does with its contacts. Empty: the
  // rows are fixed.
  std::function<bool(const Eigen::VectorXd& x)> update_rows;
};

struct SqpResult {
  enum class Status { Solved, Stalled, IterationLimit, TimeLimit, LineSearchFailed, QpFailed, EvaluationFailed, Infeasible };
  Status status = Status::EvaluationFailed;
  Eigen::VectorXd solution;         // the last accepted iterate (the best feasible one when stalled)
  ProgramMultipliers multipliers;   // in Ipopt's convention and the program's units
  double objective = 0.0;           // unscaled
  double infeasibility = 0.0;       // the largest row violation at the solution, unscaled
  int iterations = 0;
  Eigen::MatrixXd hessian;  // the last BFGS matrix and merit penalty (for SqpOptions)
  double penalty = 1.0;
};

const char* to_string(SqpResult::Status status);

SqpResult solve_sqp(Program& program, const SqpOptions& options = {});

}  // namespace amflat::detail
