// Truncated Taylor series ("jets") in time: x(t0 + h) = sum_n a[n] h^n, a[n] = x^(n)(t0) / n!.
// Arithmetic on jets propagates exact time derivatives through any formula written for a
// scalar, up to order N, with no finite differences. The coefficient type S may itself be an
// automatic-differentiation scalar, which gives derivatives with respect to the flat outputs.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <type_traits>

namespace amflat {

template <class S, int N>
struct Jet {
  std::array<S, N + 1> a;  // Taylor coefficients

  // For results about to be overwritten: skips the zero fill (measurably cheaper for AD scalars).
  struct Uninitialized {};
  explicit Jet(Uninitialized) {}

  Jet() {
    for (auto& x : a) x = S(0.0);
  }
  Jet(const S& value) {  // NOLINT: a constant is a jet with zero derivatives
    a[0] = value;
    for (int n = 1; n <= N; ++n) a[n] = S(0.0);
  }
  template <class T, std::enable_if_t<std::is_arithmetic_v<T> && !std::is_same_v<S, T>, int> = 0>
  Jet(T value) : Jet(S(static_cast<double>(value))) {}  // NOLINT

  // A jet from the derivatives x, x', x'', ... (missing higher ones are zero).
  template <class... D>
  static Jet from_derivatives(const D&... derivatives) {
    static_assert(sizeof...(D) <= N + 1, "too many derivatives for this jet order");
    Jet j;
    const S d[] = {S(derivatives)...};
    double factorial = 1.0;
    for (int n = 0; n < static_cast<int>(sizeof...(D)); ++n) {
      if (n > 0) factorial *= n;
      j.a[n] = d[n] / factorial;
    }
    return j;
  }

  // The n-th time derivative at t0.
  S derivative(int n) const {
    if (n < 2) return a[n];
    double factorial = 1.0;
    for (int i = 2; i <= n; ++i) factorial *= i;
    return a[n] * factorial;
  }
  const S& value() const { return a[0]; }

  Jet& operator+=(const Jet& o) {
    for (int n = 0; n <= N; ++n) a[n] += o.a[n];
    return *this;
  }
  Jet& operator-=(const Jet& o) {
    for (int n = 0; n <= N; ++n) a[n] -= o.a[n];
    return *this;
  }
  Jet& operator*=(const Jet& o) { return *this = *this * o; }
  Jet& operator/=(const Jet& o) { return *this = *this / o; }

  friend EIGEN_STRONG_INLINE Jet operator+(Jet x, const Jet& y) { return x += y; }
  friend EIGEN_STRONG_INLINE Jet operator-(Jet x, const Jet& y) { return x -= y; }
  friend EIGEN_STRONG_INLINE Jet operator-(const Jet& x) {
    Jet r{Uninitialized{}};
    for (int n = 0; n <= N; ++n) r.a[n] = -x.a[n];
    return r;
  }
  friend EIGEN_STRONG_INLINE Jet operator*(const Jet& x, const Jet& y) {
    Jet r{Uninitialized{}};
    for (int n = 0; n <= N; ++n) {
      r.a[n] = x.a[0] * y.a[n];
      for (int k = 1; k <= n; ++k) r.a[n] += x.a[k] * y.a[n - k];
    }
    return r;
  }
  friend EIGEN_STRONG_INLINE Jet operator/(const Jet& x, const Jet& y) {
    Jet q{Uninitialized{}};
    for (int n = 0; n <= N; ++n) {
      q.a[n] = x.a[n];
      for (int k = 1; k <= n; ++k) q.a[n] -= y.a[k] * q.a[n - k];
      q.a[n] /= y.a[0];
    }
    return q;
  }
  // Scaling by a plain number: N + 1 products instead of a full jet product.
  template <class T, std::enable_if_t<std::is_arithmetic_v<T>, int> = 0>
  friend EIGEN_STRONG_INLINE Jet operator*(const Jet& x, T c) {
    Jet r{Uninitialized{}};
    for (int n = 0; n <= N; ++n) r.a[n] = x.a[n] * static_cast<double>(c);
    return r;
  }
  template <class T, std::enable_if_t<std::is_arithmetic_v<T>, int> = 0>
  friend EIGEN_STRONG_INLINE Jet operator*(T c, const Jet& x) {
    return x * c;
  }
  // Ordering looks at the values only (as Eigen's pivoting needs); equality at every coefficient.
  friend bool operator<(const Jet& x, const Jet& y) { return x.a[0] < y.a[0]; }
  friend bool operator>(const Jet& x, const Jet& y) { return x.a[0] > y.a[0]; }
  friend bool operator==(const Jet& x, const Jet& y) { return x.a == y.a; }
  friend bool operator!=(const Jet& x, const Jet& y) { return !(x == y); }
};

// d/dt of a jet; the result is exact to order N - 1 (its top coefficient is zero).
template <class S, int N>
Jet<S, N> time_derivative(const Jet<S, N>& x) {
  Jet<S, N> d;
  for (int n = 0; n < N; ++n) d.a[n] = x.a[n + 1] * double(n + 1);
  d.a[N] = S(0.0);
  return d;
}

template <class S, int N>
Jet<S, N> sqrt(const Jet<S, N>& x) {
  using std::sqrt;
  Jet<S, N> r;
  r.a[0] = sqrt(x.a[0]);
  for (int n = 1; n <= N; ++n) {
    S sum = x.a[n];
    for (int k = 1; k < n; ++k) sum -= r.a[k] * r.a[n - k];
    r.a[n] = sum / (2.0 * r.a[0]);
  }
  return r;
}

// sin and cos together: n s_n = sum_k k u_k c_{n-k}, n c_n = -sum_k k u_k s_{n-k}.
template <class S, int N>
void sin_cos(const Jet<S, N>& u, Jet<S, N>& s, Jet<S, N>& c) {
  using std::cos;
  using std::sin;
  s.a[0] = sin(u.a[0]);
  c.a[0] = cos(u.a[0]);
  for (int n = 1; n <= N; ++n) {
    S ss = u.a[1] * c.a[n - 1];
    S cc = u.a[1] * s.a[n - 1];
    for (int k = 2; k <= n; ++k) {
      ss += double(k) * u.a[k] * c.a[n - k];
      cc += double(k) * u.a[k] * s.a[n - k];
    }
    s.a[n] = ss / double(n);
    c.a[n] = -cc / double(n);
  }
}

template <class S, int N>
Jet<S, N> sin(const Jet<S, N>& u) {
  Jet<S, N> s, c;
  sin_cos(u, s, c);
  return s;
}

template <class S, int N>
Jet<S, N> cos(const Jet<S, N>& u) {
  Jet<S, N> s, c;
  sin_cos(u, s, c);
  return c;
}

}  // namespace amflat

namespace Eigen {

template <class S, int N>
struct NumTraits<amflat::Jet<S, N>> : NumTraits<double> {
  using Real = amflat::Jet<S, N>;
  using NonInteger = amflat::Jet<S, N>;
  using Nested = amflat::Jet<S, N>;
  using Literal = amflat::Jet<S, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = N + 1,
    AddCost = N + 1,
    MulCost = (N + 1) * (N + 2) / 2
  };
};

// Plain numbers times jets inside Eigen expressions (constant model matrices times jet vectors).
template <class S, int N>
struct ScalarBinaryOpTraits<amflat::Jet<S, N>, double, internal::scalar_product_op<amflat::Jet<S, N>, double>> {
  using ReturnType = amflat::Jet<S, N>;
};
template <class S, int N>
struct ScalarBinaryOpTraits<double, amflat::Jet<S, N>, internal::scalar_product_op<double, amflat::Jet<S, N>>> {
  using ReturnType = amflat::Jet<S, N>;
};

}  // namespace Eigen
