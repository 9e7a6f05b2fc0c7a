// The knot derivatives that minimize the smoothness cost for given segment durations, and
// their exact sensitivity to the durations (internal).
//
// With every knot value fixed (task points and planner waypoints passed exactly, rests with
// zero derivatives), the cost sum_s 1/2 z_s^T H_s(T_s) z_s is quadratic in the free knot
// derivatives F: F* = -H_FF^-1 b_F. Differentiating the optimality condition H_FF F* + b_F = 0
// gives dF*/dT_s = -H_FF^-1 (dH_s/dT_s z_s)_F, and by the envelope theorem the optimal cost
// has dJ*/dT_s = 1/2 z_s^T dH_s/dT_s z_s. This is the classic unconstrained minimum-snap
// solution with the durations as the only decision variables.
#pragma once

#include "flat_segments.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat::detail {

// The parameters p of the solution: the durations (N), then `values`, fixed entries of x
// that are decision variables of the NLP (e.g. a via knot's CoM, whose base origin is held
// by an equality instead). F* is linear in them: dF*/dv_i = -H_FF^-1 H_F,i, and by the
// envelope theorem dJ*/dv_i = (H z)_i.
struct KnotDerivativeSolution {
  Eigen::VectorXd x;       // the full decision vector with F* filled in (durations and values as given)
  Eigen::MatrixXd dx_dp;   // variables x (segments + values): the durations' and values' rows are unit
  double cost = 0.0;       // smoothness cost at F*
  Eigen::VectorXd dcost_dp;
  // d2J*/dp2, where asked: W^T (d2J/d(x,T)2) W with W = d(x,T)/dp, the reduced Hessian of the
  // cost minimized over F (the term with d2F*/dp2 vanishes, as dJ/dF = 0 at F*).
  Eigen::MatrixXd d2cost_dp2;
  bool ok = false;         // false when H_FF is not positive definite (a degenerate problem)
};

// `x_fixed` holds the fixed entries (values, rest derivatives); `free` flags F; `values`
// (indices of fixed entries of x, already set in x_fixed) are parameters like the durations.
KnotDerivativeSolution solve_knot_derivatives(const FlatSegments& segments, const Eigen::VectorXd& x_fixed,
                                              const std::vector<bool>& free, const Eigen::VectorXd& durations,
                                              const Eigen::Vector3d& weights, const std::vector<int>& values = {},
                                              bool with_hessian = false);

}  // namespace amflat::detail
