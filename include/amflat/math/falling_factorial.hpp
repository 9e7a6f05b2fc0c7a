// n! / (n - k)!: the factor of d^k/du^k u^n = n! / (n - k)! u^(n - k) in polynomial algebra.
#pragma once

namespace amflat {

// Zero when k > n.
constexpr double falling_factorial(int n, int k) {
  if (k > n) return 0.0;
  double f = 1.0;
  for (int i = 0; i < k; ++i) f *= n - i;
  return f;
}

}  // namespace amflat
