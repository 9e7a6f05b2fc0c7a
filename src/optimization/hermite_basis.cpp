#include "amflat/optimization/hermite_basis.hpp"

#include "amflat/math/falling_factorial.hpp"

#include <Eigen/LU>

#include <stdexcept>
#include <string>

namespace amflat {

HermiteBasis::HermiteBasis(int order) : order_(order) {
  if (order < 0 || order > kMaxOrder)
    throw std::invalid_argument("a Hermite basis needs order 0 to " + std::to_string(kMaxOrder));
  const int n = functions();
  // Row index(e, j) of M: d^j/du^j of the monomials at u = e; the basis is M^-1's columns.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int e = 0; e < 2; ++e)
    for (int j = 0; j <= order_; ++j)
      for (int p = j; p <= degree(); ++p) M(index(e, j), p) = falling_factorial(p, j) * (e == 0 ? (p == j ? 1.0 : 0.0) : 1.0);
  coefficients_ = M.fullPivLu().inverse().transpose();
}

HermiteBasis::Values HermiteBasis::derivative(double u, int n) const {
  Values row = Values::Zero(degree() + 1);
  double power = 1.0;  // u^(p - n)
  for (int p = n; p <= degree(); ++p, power *= u) row[p] = falling_factorial(p, n) * power;
  return coefficients_.lazyProduct(row);
}

}  // namespace amflat
