// n! / (n - k)!: the factor of d^k/du^k u^n = n! / (n - k)! u^(n - k) in polynomial algebra.
#pragma once

namespace amflat {

namespace falling_factorial_detail {

constexpr double product(int n, int k) {
  double f = 1.0;
  for (int i = 0; i < k; ++i) f *= n - i;
  return f;
}

// The values for n, k < 16 (every polynomial here has degree 9 or less), made at compile
// time: the audit's and the fine check's Horner loops read one per coefficient.
struct Table {
  static constexpr int kSize = 16;
  double value[kSize][kSize] = {};
  constexpr Table() {
    for (int n = 0; n < kSize; ++n)
      for (int k = 0; k <= n; ++k) value[n][k] = product(n, k);
  }
};
inline constexpr Table kTable{};

}  // namespace falling_factorial_detail

// Zero when k > n.
constexpr double falling_factorial(int n, int k) {
  if (k > n) return 0.0;
  if (n < falling_factorial_detail::Table::kSize && k >= 0) return falling_factorial_detail::kTable.value[n][k];
  return falling_factorial_detail::product(n, k);
}

}  // namespace amflat
