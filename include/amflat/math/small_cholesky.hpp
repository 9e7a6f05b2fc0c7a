// Cholesky factorization H = L L^T of a small symmetric positive definite matrix and its
// solves, in plain loops. The mass matrices (6 + k <= 14) and the CLF-QP's Hessian are
// factorized at every integrator stage or control update; at these sizes Eigen's LLT and
// LDLT spend most of their time in size dispatch and panel logic.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace amflat {

template <class Matrix>
class SmallCholesky {
  static_assert(!(Matrix::Flags & Eigen::RowMajorBit), "column-major storage is assumed");

 public:
  SmallCholesky() = default;
  explicit SmallCholesky(const Matrix& H) { compute(H); }

  // Factorizes H (its lower triangle is read). False, as Eigen's LLT, when a pivot is <= 0:
  // H is not numerically positive definite and the factor is unusable.
  bool compute(const Matrix& H) {
    L_ = H;
    const Eigen::Index n = L_.rows();
    ok_ = true;
    for (Eigen::Index j = 0; j < n; ++j) {
      double pivot = L_(j, j);
      for (Eigen::Index l = 0; l < j; ++l) pivot -= L_(j, l) * L_(j, l);
      if (pivot <= 0.0) ok_ = false;
      L_(j, j) = std::sqrt(pivot);
      for (Eigen::Index i = j + 1; i < n; ++i) {
        double sum = L_(i, j);
        for (Eigen::Index l = 0; l < j; ++l) sum -= L_(i, l) * L_(j, l);
        L_(i, j) = sum / L_(j, j);
      }
    }
    return ok_;
  }
  bool ok() const { return ok_; }
  // L in the lower triangle (the strict upper triangle holds H's entries).
  const Matrix& matrixL() const { return L_; }

  // H^{-1} B, column by column, in place.
  template <class Derived>
  void solve_in_place(Eigen::MatrixBase<Derived>& B) const {
    const Eigen::Index n = L_.rows();
    const double* L = L_.data();  // column-major, leading dimension n
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      for (Eigen::Index i = 0; i < n; ++i) {  // L y = b
        double sum = B(i, c);
        for (Eigen::Index l = 0; l < i; ++l) sum -= L[i + l * n] * B(l, c);
        B(i, c) = sum / L[i + i * n];
      }
      for (Eigen::Index i = n - 1; i >= 0; --i) {  // L^T x = y: L's column i, contiguous
        double sum = B(i, c);
        for (Eigen::Index l = i + 1; l < n; ++l) sum -= L[l + i * n] * B(l, c);
        B(i, c) = sum / L[i + i * n];
      }
    }
  }
  template <class Derived>
  typename Derived::PlainObject solve(const Eigen::MatrixBase<Derived>& B) const {
    typename Derived::PlainObject X = B;
    solve_in_place(X);
    return X;
  }

 private:
  Matrix L_;
  bool ok_ = false;
};

}  // namespace amflat
