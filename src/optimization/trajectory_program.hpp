// The trajectory program (internal): the decision variables p = [segment durations, values
// (moving via points' CoMs, free knots' CoM, yaw and joints)], the objective and the rows (the
// limit set's rows at every collocation point, the via equalities, the clearance rows), with
// their bounds and exact derivatives. For each p the other knot derivatives are the
// minimum-snap ones (knot_derivatives.hpp); the rows go through the exact flatness map, and
// their Jacobians chain the flatness map's (dual numbers) with the minimum-snap solution's
// sensitivity to p. No solver appears here: ipopt_program.hpp and sqp_solver.hpp solve it.
#pragma once
#include "clearance_rows.hpp"
#include "flat_segments.hpp"
#include "knot_derivatives.hpp"
#include "program.hpp"

#include "amflat/limits/limit_set.hpp"
#include "amflat/model/model.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <vector>

namespace amflat::detail {

// The durations and values of p = [T, values] into the NLP's data: x_fixed with the values set.
Eigen::VectorXd fixed_with_values(const struct ProgramData& d, const Eigen::VectorXd& p);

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

struct ProgramData {
  explicit ProgramData(FlatSegments s) : segments(std::move(s)) {}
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
  // Rows are evaluated on up to `threads` threads (0: one per core); each thread after the
  // first measures with its own copy of the checker (queries move the robot's objects).
  int threads = 1;
  std::vector<std::shared_ptr<CollisionChecker>> checker_copies;
  // The threads for `items` points, at most one per checker, and the checker of each.
  int workers(std::size_t items) const;
  CollisionChecker& worker_checker(int worker) const;
  std::vector<CollocationPoint> clearance_points;
  ClearancePairs clearance;
  // Travel: sum over consecutive knots of w_a (a_{i+1} - a_i)^2 per angle channel a (yaw,
  // joints), so that free knots do not wander.
  Eigen::VectorXd travel_weights;
  Eigen::Vector3d smoothness_weights = Eigen::Vector3d::Ones();  // snap, yaw jerk, joint jerk
  double time_weight = 0.0;
};

class TrajectoryProgram final : public Program {
 public:
  explicit TrajectoryProgram(const ProgramData& data) : data_(data) {}

  const ProgramData& data() const { return data_; }
  int variables() const override { return data_.segments.segments() + static_cast<int>(data_.values.size()); }
  // Row layout: the points' limit rows (LimitSet::rows() each), then 3 per via, then the
  // clearance rows.
  int rows() const override { return clearance_row_offset() + clearance_rows_count(); }
  int rows_per_point() const { return data_.limits->rows(); }
  int via_row_offset() const { return static_cast<int>(data_.points.size()) * rows_per_point(); }
  int clearance_row_offset() const { return via_row_offset() + 3 * static_cast<int>(data_.vias.size()); }
  int clearance_rows_count() const;

  Eigen::VectorXd start() const override;
  // Infinite where there is no bound.
  void variable_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  // Each limit row's bound pulled in by 1e-4 of its range (a solver meets bounds to its
  // tolerance, and the fine check then finds the trajectory inside the bounds themselves),
  // except the exact_bounds(); the via rows are equalities.
  void row_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  // The objective by its size at the start (10 there), each row by its bound's size; the via
  // and clearance rows in metres.
  double objective_scaling() const override;
  Eigen::VectorXd row_scaling() const override;

  // Per segment, the point rows (LimitSet::rows() order) whose lower or upper bound is the
  // bound itself rather than its inset: those a pinned knot (a task point) at the segment's
  // end meets within the inset, with the segment's payload. Empty for a segment without any.
  struct ExactBound {
    bool lower = false, upper = false;
  };
  std::vector<std::vector<ExactBound>> exact_bounds() const;

  // Moves to p (n = variables() entries; cached): the knot derivatives there. False where the
  // minimum-snap system is degenerate.
  bool set_point(const double* p) override;
  // At the point set (after a true set_point):
  double objective() const override;
  Eigen::VectorXd objective_gradient() const override;
  // The objective's exact Hessian: one solve of the knot derivatives (no flatness map), with
  // its sensitivities giving the smoothness cost's reduced Hessian in closed form.
  bool objective_hessian(const Eigen::VectorXd& p, Eigen::MatrixXd& H) const override;
  // The rows and their Jacobian (rows() x variables()), computed once per point. False at a
  // singular point of the flatness map or where a clearance pair overlaps.
  bool evaluate_rows() override;
  // The rows' values alone (row_values(); row_jacobian() is not updated): the cheaper double
  // maps, for a solver's trial points. False as evaluate_rows.
  bool evaluate_row_values() override;
  const Eigen::VectorXd& row_values() const override { return g_; }
  const Eigen::MatrixXd& row_jacobian() const override { return dg_dp_; }
  const Eigen::VectorXd& point() const { return cached_p_; }
  // Each clearance point's pose at the point of the last evaluate_rows() (none where it is
  // singular or the evaluation stopped before it): where the pairs' update looks.
  const std::vector<std::optional<RobotConfiguration>>& clearance_poses() const { return clearance_poses_; }
  // The pairs of these clearance points changed in the data (the pairs' update): the next
  // evaluate_rows() at the point set evaluates their rows and moves the others' (which stand)
  // to their new places; every row where the last evaluation at this point failed.
  void rows_changed(std::vector<std::size_t> clearance_points);

 private:
  // f(w, i0, i1) for each travel term w (x[i1] - x[i0])^2 with w != 0 (consecutive knots'
  // angle values; defined in the .cpp).
  template <class F>
  void each_travel_step(const F& f) const;
  double travel_cost(const KnotDerivativeSolution& knots, Eigen::VectorXd* grad_p) const;
  Eigen::VectorXd gradient_of(const KnotDerivativeSolution& knots) const;  // the objective's, at those knots

  // The workers for `items` rows' points, and the checker worker w measures with.
  // The points' rows on the workers (the .cpp's evaluations only).
  template <class Scratch, class Limit, class Clearance>
  bool each_point(const Limit& limit, const Clearance& clearance, const std::vector<std::size_t>* only = nullptr) const;

  const ProgramData& data_;
  Eigen::VectorXd cached_p_;
  bool cached_ok_ = false, rows_ready_ = false, rows_ok_ = false, values_ready_ = false, values_ok_ = false;
  KnotDerivativeSolution knots_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd dg_dp_;
  std::vector<std::optional<RobotConfiguration>> clearance_poses_;
  // The first row of each clearance point at the last evaluate_rows(), and the end; the
  // points rows_changed() named since.
  std::vector<Eigen::Index> evaluated_starts_;
  std::vector<std::size_t> changed_points_;
};

}  // namespace amflat::detail
