#include "amflat/flatness/piecewise_polynomial.hpp"

#include "amflat/math/falling_factorial.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amflat {
namespace {

// Row of d^k/du^k [u^0 .. u^degree] at u.
Eigen::RowVectorXd basis_derivative(int degree, double u, int k) {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(degree + 1);
  double power = 1.0;  // u^(n - k)
  for (int n = k; n <= degree; ++n, power *= u) row[n] = falling_factorial(n, k) * power;
  return row;
}

// The integral over u in [0, 1] of (d^r/du^r p)^2 as a quadratic form in the coefficients.
Eigen::MatrixXd cost_matrix(int degree, int r) {
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(degree + 1, degree + 1);
  for (int m = r; m <= degree; ++m)
    for (int n = r; n <= degree; ++n) Q(m, n) = falling_factorial(m, r) * falling_factorial(n, r) / (m + n - 2 * r + 1);
  return Q;
}

}  // namespace

PiecewisePolynomial::PiecewisePolynomial(double t0, std::vector<double> durations,
                                         std::vector<Eigen::MatrixXd> coefficients)
    : durations_(std::move(durations)), coefficients_(std::move(coefficients)) {
  if (durations_.empty() || durations_.size() != coefficients_.size())
    throw std::invalid_argument("a piecewise polynomial needs one coefficient matrix per segment");
  knots_ = {t0};
  for (std::size_t s = 0; s < durations_.size(); ++s) {
    if (!(durations_[s] > 0.0) || !std::isfinite(durations_[s]))
      throw std::invalid_argument("segment " + std::to_string(s) + " has a non-positive duration");
    if (coefficients_[s].rows() != coefficients_.front().rows() || coefficients_[s].cols() != coefficients_.front().cols())
      throw std::invalid_argument("segments differ in channels or degree");
    knots_.push_back(knots_.back() + durations_[s]);
  }
}

int PiecewisePolynomial::segment_at(double t) const {
  const auto it = std::upper_bound(knots_.begin() + 1, knots_.end() - 1, t);
  return static_cast<int>(it - (knots_.begin() + 1));
}

Eigen::VectorXd PiecewisePolynomial::derivative(int s, double t, int order) const {
  const double T = durations_[s];
  const double u = std::clamp((t - knots_[s]) / T, 0.0, 1.0);
  return coefficients_[s] * basis_derivative(degree(), u, order).transpose() / std::pow(T, order);
}

void PiecewisePolynomial::derivatives(int s, double t, int max_order, Eigen::MatrixXd& out) const {
  const double T = durations_[s];
  const double u = std::clamp((t - knots_[s]) / T, 0.0, 1.0);
  const int N = degree() + 1;
  const Eigen::MatrixXd& a = coefficients_[s];
  out.resize(a.rows(), max_order + 1);
  // Horner's rule per derivative, d^k/du^k = sum_n n!/(n-k)! a_n u^(n-k), with no temporaries:
  // the audit and the fine check evaluate thousands of samples.
  double scale = 1.0;  // T^-k: d^k/dt^k = T^-k d^k/du^k
  for (int k = 0; k <= max_order; ++k, scale /= T)
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      double v = 0.0;
      for (int n = N - 1; n >= k; --n) v = v * u + falling_factorial(n, k) * a(r, n);
      out(r, k) = v * scale;
    }
}

PiecewisePolynomial minimum_derivative_fit(const MinimumDerivativeProblem& p) {
  const int S = static_cast<int>(p.durations.size()), N = p.degree + 1;
  if (S < 1) throw std::invalid_argument("no segments");
  if (static_cast<int>(p.values_before.size()) != S + 1)
    throw std::invalid_argument("need one value per knot (" + std::to_string(S + 1) + ")");
  const int channels = static_cast<int>(p.values_before.front().size());
  const std::vector<Eigen::VectorXd>& after = p.values_after.empty() ? p.values_before : p.values_after;
  if (static_cast<int>(after.size()) != S + 1) throw std::invalid_argument("need one after-value per knot");
  std::vector<bool> rest = p.rest.empty() ? std::vector<bool>(S + 1, false) : p.rest;
  if (static_cast<int>(rest.size()) != S + 1) throw std::invalid_argument("need one rest flag per knot");
  rest.front() = rest.back() = true;
  for (int i = 0; i <= S; ++i) {
    if (p.values_before[i].size() != channels || after[i].size() != channels)
      throw std::invalid_argument("knot " + std::to_string(i) + " has a different channel count");
    if (i > 0 && i < S && !rest[i] && p.values_before[i] != after[i])
      throw std::invalid_argument("knot " + std::to_string(i) + " jumps but is not a rest knot");
  }
  if (p.cost_order < 1 || p.continuity < 0 || p.rest_order < 0 || p.degree < p.cost_order ||
      2 * (1 + p.rest_order) > N || 2 + p.continuity > N)
    throw std::invalid_argument("degree too low for the cost, continuity and rest conditions");

  // Unknowns: the N normalized coefficients of every segment. Constraint rows in physical
  // derivatives: d^k/dt^k = T^-k d^k/du^k.
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<Eigen::VectorXd> rhs;
  auto add = [&](int s, const Eigen::RowVectorXd& local, const Eigen::VectorXd& value, int s2 = -1,
                 const Eigen::RowVectorXd& local2 = {}) {
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(S * N);
    r.segment(s * N, N) = local;
    if (s2 >= 0) r.segment(s2 * N, N) = local2;
    rows.push_back(r);
    rhs.push_back(value);
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(channels);
  for (int s = 0; s < S; ++s) {
    add(s, basis_derivative(p.degree, 0.0, 0), after[s]);
    add(s, basis_derivative(p.degree, 1.0, 0), p.values_before[s + 1]);
  }
  for (int i = 0; i <= S; ++i) {
    if (rest[i]) {
      for (int k = 1; k <= p.rest_order; ++k) {
        if (i > 0) add(i - 1, basis_derivative(p.degree, 1.0, k) / std::pow(p.durations[i - 1], k), zero);
        if (i < S) add(i, basis_derivative(p.degree, 0.0, k) / std::pow(p.durations[i], k), zero);
      }
    } else {
      for (int k = 1; k <= p.continuity; ++k)
        add(i - 1, basis_derivative(p.degree, 1.0, k) / std::pow(p.durations[i - 1], k), zero, i,
            -basis_derivative(p.degree, 0.0, k) / std::pow(p.durations[i], k));
    }
  }
  const int M = static_cast<int>(rows.size());
  // KKT: [Q A^T; A 0] [a; lambda] = [0; b], the cost in physical time: T^(1 - 2r) Q_u.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(S * N + M, S * N + M);
  const Eigen::MatrixXd Qu = cost_matrix(p.degree, p.cost_order);
  for (int s = 0; s < S; ++s) K.block(s * N, s * N, N, N) = Qu * std::pow(p.durations[s], 1 - 2 * p.cost_order);
  for (int r = 0; r < M; ++r) {
    K.block(S * N + r, 0, 1, S * N) = rows[r];
    K.block(0, S * N + r, S * N, 1) = rows[r].transpose();
  }
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(S * N + M, channels);
  for (int r = 0; r < M; ++r) B.row(S * N + r) = rhs[r].transpose();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  if (lu.rank() < K.rows()) throw std::invalid_argument("the interpolation conditions are singular");
  const Eigen::MatrixXd X = lu.solve(B);
  if (!X.allFinite() || (K * X - B).norm() > 1e-8 * (1.0 + B.norm()))
    throw std::invalid_argument("the interpolation system could not be solved accurately");

  std::vector<Eigen::MatrixXd> coefficients(S);
  for (int s = 0; s < S; ++s) coefficients[s] = X.block(s * N, 0, N, channels).transpose();
  return PiecewisePolynomial(p.t0, p.durations, coefficients);
}

double derivative_cost(const PiecewisePolynomial& p, int channel, int order) {
  const Eigen::MatrixXd Qu = cost_matrix(p.degree(), order);
  double cost = 0.0;
  for (int s = 0; s < p.segments(); ++s) {
    const Eigen::VectorXd a = p.coefficients(s).row(channel).transpose();
    cost += a.dot(Qu * a) * std::pow(p.durations()[s], 1 - 2 * order);
  }
  return cost;
}

}  // namespace amflat
