// The time-allocation NLP as an Ipopt TNLP (internal): the segment durations are the decision
// variables; for each choice the knot derivatives are the minimum-snap ones
// (knot_derivatives.hpp), and the constraints at the collocation points go through the exact
// flatness map. Jacobians are exact: the flatness map's (dual numbers) chained with the
// minimum-snap solution's sensitivity to the durations.
#pragma once

#include "clearance_rows.hpp"
#include "flat_segments.hpp"
#include "knot_derivatives.hpp"
#include "stall_watch.hpp"

#include "amflat/limits/limit_set.hpp"
#include "amflat/model/model.hpp"

#include <coin/IpTNLP.hpp>

#include <Eigen/Core>

#include <vector>

namespace amflat::detail {

// The durations and values of p = [T, values] into the NLP's data: x_fixed with the values set.
Eigen::VectorXd fixed_with_values(const struct TimeAllocationData& d, const Eigen::VectorXd& p);

struct CollocationPoint {
  int segment = 0;
  double u = 0.0;  // normalized time in the segment
};

// A via point passed moving: the base origin at its knot (the start of `segment`) equals
// p_WB, an equality through the flatness map (its knot's CoM is a value parameter).
struct ViaEquality {
  int segment = 0;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
};

struct TimeAllocationData;
struct TimeAllocationData {
  explicit TimeAllocationData(FlatSegments s) : segments(std::move(s)) {}
  FlatSegments segments;
  // Entries of x that are NLP variables (after the durations): first the via knots' CoMs (3
  // per via, in the order of `vias`), then the free knots' CoM, yaw and joints.
  std::vector<int> values;
  Eigen::VectorXd values_start, values_lower, values_upper;
  std::vector<ViaEquality> vias;      // rows after the collocation points' (3 each)
  std::vector<Model> segment_models;  // the model with each segment's payload
  Eigen::VectorXd x_fixed;            // knot values and rest derivatives
  std::vector<bool> free;             // the knot derivatives solved for
  Eigen::VectorXd T_lower, T_upper, T_start;
  const LimitSet* limits = nullptr;   // its rows at every collocation point
  std::vector<CollocationPoint> points;
  // Clearance rows (after the via equalities) at each clearance point, one per pair of its
  // segment; none without a checker.
  CollisionChecker* checker = nullptr;
  std::vector<CollocationPoint> clearance_points;
  ClearancePairs clearance;
  // Travel: sum over consecutive knots of w_a (a_{i+1} - a_i)^2 per angle channel a (yaw,
  // joints), so that free knots do not wander.
  Eigen::VectorXd travel_weights;
  Eigen::Vector3d smoothness_weights = Eigen::Vector3d::Ones();  // snap, yaw jerk, joint jerk
  double time_weight = 0.0;
  bool dense_bfgs = true;  // eval_h's own dense BFGS (Ipopt "exact"), else Ipopt's limited-memory
};

// Ipopt's multipliers at a solution: of the duration bounds (z_L, z_U) and of the rows
// (lambda, in the order of TimeAllocationData::points).
struct NlpMultipliers {
  Eigen::VectorXd z_L, z_U, lambda;
};

class TimeAllocationNlp final : public Ipopt::TNLP {
 public:
  // warm_start: the multipliers to start from, one per duration bound and per row. Null:
  // Ipopt's own initialization.
  explicit TimeAllocationNlp(const TimeAllocationData& data, const NlpMultipliers* warm_start = nullptr);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n, Ipopt::Number* x_scaling,
                              bool& use_g_scaling, Ipopt::Index m, Ipopt::Number* g_scaling) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  // A dense damped-BFGS approximation of the Lagrangian's Hessian, kept by this NLP (its few
  // variables make a dense one cheap; Ipopt's limited-memory one costs extra backsolves).
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  // Stops a stalled solve (see stalled()).
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number d_norm,
                             Ipopt::Number regularization_size, Ipopt::Number alpha_du, Ipopt::Number alpha_pr,
                             Ipopt::Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  const Eigen::VectorXd& solution() const { return solution_; }  // durations, then the values
  const NlpMultipliers& multipliers() const { return multipliers_; }
  // Row layout: the points' limit rows, then 3 per via, then the clearance rows.
  // Per segment, the point rows (LimitSet::rows() order) whose lower or upper bound is the
  // bound itself rather than its inset: those a pinned knot (a task point) at the segment's
  // end meets within the inset, with the segment's payload. Empty for a segment without any.
  struct ExactBound {
    bool lower = false, upper = false;
  };
  std::vector<std::vector<ExactBound>> exact_bounds() const;
  int via_row_offset() const { return static_cast<int>(data_.points.size()) * rows_per_point(); }
  int clearance_row_offset() const { return via_row_offset() + 3 * static_cast<int>(data_.vias.size()); }
  int clearance_rows_count() const;
  double objective() const { return objective_; }
  int iterations() const { return iterations_; }
  bool has_solution() const { return solution_.size() > 0; }
  // The solve was stopped because the best feasible iterate's objective had not improved by
  // kStallImprovement of itself for kStallIterations iterations; solution() is that iterate.
  // Clearance rows against flat faces are not differentiable where a part's face or edge is
  // parallel to the obstacle's (the closest point jumps from corner to corner), and there
  // Ipopt's dual infeasibility stays of order 0.1 while the iterate only circles; the fine
  // check certifies what comes out, not Ipopt's optimality test.
  bool stalled() const { return stall_watch_.stalled(); }

 private:
  bool update(const double* p);  // solution, constraint values and Jacobian at p = [T, values] (cached)
  int rows_per_point() const { return data_.limits->rows(); }
  double travel_cost(Eigen::VectorXd* grad_p) const;  // at the cached solution
  Eigen::VectorXd objective_gradient() const;         // with respect to p, at the cached solution

  const TimeAllocationData& data_;
  const NlpMultipliers* warm_start_;
  NlpMultipliers multipliers_;
  Eigen::VectorXd cached_p_;
  bool cached_ok_ = false, constraints_ready_ = false;
  KnotDerivativeSolution knots_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd dg_dp_;
  Eigen::VectorXd solution_;
  // The BFGS state: the last point's gradient of f and Jacobian of g, and B.
  Eigen::VectorXd bfgs_p_, bfgs_grad_f_;
  Eigen::MatrixXd bfgs_J_, bfgs_B_;
  double objective_ = 0.0;
  int iterations_ = 0;
  Eigen::VectorXd iterate_p_;  // the current iterate, as eval_h last saw it (for the watch)
  StallWatch stall_watch_;
};

}  // namespace amflat::detail
