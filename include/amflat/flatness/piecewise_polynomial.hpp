// Piecewise polynomials in time, the parametrization of the flat outputs for trajectory
// optimization: per segment and channel p(t) = sum_n a_n u^n with u = (t - t_i) / T_i in
// [0, 1] (normalized, so that high degrees stay well conditioned).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace amflat {

class PiecewisePolynomial {
 public:
  PiecewisePolynomial() = default;
  // coefficients[s]: channels x (degree + 1), in the normalized time of segment s. Throws
  // std::invalid_argument on non-positive durations or mismatched sizes.
  PiecewisePolynomial(double t0, std::vector<double> durations, std::vector<Eigen::MatrixXd> coefficients);

  int channels() const { return static_cast<int>(coefficients_.front().rows()); }
  int segments() const { return static_cast<int>(durations_.size()); }
  int degree() const { return static_cast<int>(coefficients_.front().cols()) - 1; }
  double start_time() const { return knots_.front(); }
  double end_time() const { return knots_.back(); }
  const std::vector<double>& knots() const { return knots_; }  // segments() + 1 times
  const std::vector<double>& durations() const { return durations_; }
  const Eigen::MatrixXd& coefficients(int segment) const { return coefficients_[segment]; }

  // The segment holding t (the last one at its end; t outside the span is clamped).
  int segment_at(double t) const;
  // d^order/dt^order of every channel at t within segment s (t in [t_s, t_s+1]).
  Eigen::VectorXd derivative(int segment, double t, int order) const;
  Eigen::VectorXd derivative(double t, int order) const { return derivative(segment_at(t), t, order); }
  // Derivatives 0..max_order of every channel at t within segment s, column n the n-th: one
  // pass over the powers of u (what a flatness-map evaluation needs, several times cheaper
  // than max_order + 1 calls of derivative()).
  void derivatives(int segment, double t, int max_order, Eigen::MatrixXd& out) const;

 private:
  std::vector<double> durations_, knots_;
  std::vector<Eigen::MatrixXd> coefficients_;
};

// Minimum-derivative interpolation (minimum snap for cost_order 4, minimum jerk for 3):
//   minimize  sum over segments of the integral of |x^(cost_order)|^2 dt
//   subject to x passing through values_before[i] (end of segment i - 1) and values_after[i]
//   (start of segment i) at every knot, derivatives 1..rest_order zero at the rest knots
//   (the first and last always), and continuity of derivatives 1..continuity at the others.
// A knot whose before and after values differ must be a rest knot (a jump at rest, e.g. the
// CoM at a payload change). Solved exactly from the KKT system, one channel at a time.
struct MinimumDerivativeProblem {
  double t0 = 0.0;
  std::vector<double> durations;              // s, > 0; knots = durations.size() + 1
  std::vector<Eigen::VectorXd> values_before;  // per knot (the first one's is unused)
  std::vector<Eigen::VectorXd> values_after;   // per knot (the last one's is unused); empty: = before
  std::vector<bool> rest;                      // per knot; empty: only the ends
  int degree = 9;
  int cost_order = 4;
  int continuity = 4;
  int rest_order = 4;
};

// Throws std::invalid_argument on an ill-posed problem (sizes, a jump off rest, a degree too
// low for the conditions, a singular system).
PiecewisePolynomial minimum_derivative_fit(const MinimumDerivativeProblem& problem);

// The cost of a fitted channel: sum of the integrals of |x^(order)|^2 dt.
double derivative_cost(const PiecewisePolynomial& p, int channel, int order);

}  // namespace amflat
