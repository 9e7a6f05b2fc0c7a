// Hermite bases on the unit interval: the polynomials of degree 2r + 1 fixed by their value and
// first r derivatives at u = 0 and u = 1. Writing each segment of a flat output in this basis
// makes the knot derivatives the decision variables: continuity to order r holds by
// construction, and a knot's values are bounded directly (waypoint passage, hover).
//
// With segment duration T and physical knot derivatives d_{e,j} (e = 0 start, 1 end), the
// n-th time derivative at t = t_s + u T is
//   x^(n)(t) = sum_{e,j} T^(j - n) H_{e,j}^(n)(u) d_{e,j}.
#pragma once

#include <Eigen/Core>

namespace amflat {

class HermiteBasis {
 public:
  static constexpr int kMaxOrder = 7;
  // The functions' values, on the stack (a segment's evaluation takes eight of them).
  using Values = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * (kMaxOrder + 1), 1>;

  explicit HermiteBasis(int order);  // 0 <= r <= kMaxOrder

  int order() const { return order_; }
  int degree() const { return 2 * order_ + 1; }
  int functions() const { return 2 * (order_ + 1); }
  // Index of H_{e,j} among the functions.
  int index(int end, int j) const { return end * (order_ + 1) + j; }
  // Monomial coefficients in u: row i holds H_i = sum_n coefficients(i, n) u^n.
  const Eigen::MatrixXd& coefficients() const { return coefficients_; }
  // d^n/du^n of every basis function at u (size functions()).
  Values derivative(double u, int n) const;

 private:
  int order_;
  Eigen::MatrixXd coefficients_;
};

}  // namespace amflat
