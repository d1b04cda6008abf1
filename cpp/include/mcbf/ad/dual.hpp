#pragma once
// Forward-mode dual numbers with N derivative directions: a value and N partial derivatives.
//
// Used as the coefficient type of mcbf::Taylor so that one Taylor propagation of the flow of
// ẋ = f(x) + G(x)·w, with w = 0 seeded as the N directions, carries both the Lie derivatives
// L_f^j h (values) and the input rows L_g L_f^(r-1) h (derivative parts). Plain fixed arrays: no
// allocation, trivially copyable, and small enough for the compiler to keep in registers.

#include <Eigen/Core>
#include <cmath>

namespace mcbf {

/// A dual number v + Σ d_k ε_k with ε_i ε_j = 0. Arithmetic and the elementary functions apply
/// the chain rule to every direction.
template <int N>
struct Dual {
  static_assert(N >= 1, "a dual number needs at least one direction");
  static constexpr int kDirections = N;

  double v = 0.0;    ///< value
  double d[N] = {};  ///< partial derivatives along the N directions

  Dual() = default;
  /// A constant (all derivatives zero); implicit so that model code can write S(0.0) and mix doubles.
  Dual(double value) : v(value) {}  // NOLINT(google-explicit-constructor)

  /// The k-th seed direction with the given value: v = value, d = e_k.
  static Dual variable(double value, int k) {
    Dual r(value);
    r.d[k] = 1.0;
    return r;
  }

  Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int k = 0; k < N; ++k) d[k] += b.d[k];
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int k = 0; k < N; ++k) d[k] -= b.d[k];
    return *this;
  }
  Dual& operator*=(const Dual& b) {
    for (int k = 0; k < N; ++k) d[k] = d[k] * b.v + v * b.d[k];
    v *= b.v;
    return *this;
  }
  Dual& operator/=(const Dual& b) {
    const double inv = 1.0 / b.v;
    v *= inv;
    for (int k = 0; k < N; ++k) d[k] = (d[k] - v * b.d[k]) * inv;
    return *this;
  }
  Dual& operator+=(double b) {
    v += b;
    return *this;
  }
  Dual& operator-=(double b) {
    v -= b;
    return *this;
  }
  Dual& operator*=(double b) {
    v *= b;
    for (int k = 0; k < N; ++k) d[k] *= b;
    return *this;
  }
  Dual& operator/=(double b) { return *this *= (1.0 / b); }

  /// Largest |d_k|: how strongly the value depends on the directions.
  double max_abs_derivative() const {
    double m = 0.0;
    for (int k = 0; k < N; ++k) {
      const double a = std::fabs(d[k]);
      m = a > m ? a : m;  // not std::fmax: that is a libm call in the hot path
    }
    return m;
  }
};

// One-line operators as a table (clang-format would give each four lines).
// clang-format off
template <int N> inline Dual<N> operator+(Dual<N> a, const Dual<N>& b) { return a += b; }
template <int N> inline Dual<N> operator-(Dual<N> a, const Dual<N>& b) { return a -= b; }
template <int N> inline Dual<N> operator*(Dual<N> a, const Dual<N>& b) { return a *= b; }
template <int N> inline Dual<N> operator/(Dual<N> a, const Dual<N>& b) { return a /= b; }
template <int N> inline Dual<N> operator+(Dual<N> a, double b) { return a += b; }
template <int N> inline Dual<N> operator-(Dual<N> a, double b) { return a -= b; }
template <int N> inline Dual<N> operator*(Dual<N> a, double b) { return a *= b; }
template <int N> inline Dual<N> operator/(Dual<N> a, double b) { return a /= b; }
template <int N> inline Dual<N> operator+(double a, Dual<N> b) { return b += a; }
template <int N> inline Dual<N> operator*(double a, Dual<N> b) { return b *= a; }
// clang-format on
template <int N>
inline Dual<N> operator-(double a, const Dual<N>& b) {
  Dual<N> r(a - b.v);
  for (int k = 0; k < N; ++k) r.d[k] = -b.d[k];
  return r;
}
template <int N>
inline Dual<N> operator/(double a, const Dual<N>& b) {
  return Dual<N>(a) / b;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a) {
  return 0.0 - a;
}
template <int N>
inline Dual<N> operator+(const Dual<N>& a) {
  return a;
}

// Comparisons look at the value only (branches in model code follow the value, as usual in AD).
// clang-format off
template <int N> inline bool operator<(const Dual<N>& a, const Dual<N>& b) { return a.v < b.v; }
template <int N> inline bool operator>(const Dual<N>& a, const Dual<N>& b) { return a.v > b.v; }
template <int N> inline bool operator<=(const Dual<N>& a, const Dual<N>& b) { return a.v <= b.v; }
template <int N> inline bool operator>=(const Dual<N>& a, const Dual<N>& b) { return a.v >= b.v; }
template <int N> inline bool operator==(const Dual<N>& a, const Dual<N>& b) { return a.v == b.v; }
template <int N> inline bool operator!=(const Dual<N>& a, const Dual<N>& b) { return a.v != b.v; }
// clang-format on

namespace detail {
/// f(a) with f'(a) = slope: the chain rule for every direction.
template <int N>
inline Dual<N> chain(const Dual<N>& a, double value, double slope) {
  Dual<N> r(value);
  for (int k = 0; k < N; ++k) r.d[k] = slope * a.d[k];
  return r;
}
}  // namespace detail

/// sin and cos together (one evaluation of each for both results and their derivatives).
template <int N>
inline void sincos(const Dual<N>& a, Dual<N>& s, Dual<N>& c) {
  const double sv = std::sin(a.v), cv = std::cos(a.v);
  s = detail::chain(a, sv, cv);
  c = detail::chain(a, cv, -sv);
}
inline void sincos(double a, double& s, double& c) {
  s = std::sin(a);
  c = std::cos(a);
}
template <int N>
inline Dual<N> sin(const Dual<N>& a) {
  return detail::chain(a, std::sin(a.v), std::cos(a.v));
}
template <int N>
inline Dual<N> cos(const Dual<N>& a) {
  return detail::chain(a, std::cos(a.v), -std::sin(a.v));
}
template <int N>
inline Dual<N> tan(const Dual<N>& a) {
  const double t = std::tan(a.v);
  return detail::chain(a, t, 1.0 + t * t);
}
template <int N>
inline Dual<N> atan(const Dual<N>& a) {
  return detail::chain(a, std::atan(a.v), 1.0 / (1.0 + a.v * a.v));
}
template <int N>
inline Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.v);
  return detail::chain(a, s, 0.5 / s);
}
template <int N>
inline Dual<N> exp(const Dual<N>& a) {
  const double e = std::exp(a.v);
  return detail::chain(a, e, e);
}
template <int N>
inline Dual<N> log(const Dual<N>& a) {
  return detail::chain(a, std::log(a.v), 1.0 / a.v);
}
template <int N>
inline Dual<N> abs(const Dual<N>& a) {
  return a.v < 0 ? -a : a;
}
template <int N>
inline Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double q = 1.0 / (x.v * x.v + y.v * y.v);
  Dual<N> r(std::atan2(y.v, x.v));
  for (int k = 0; k < N; ++k) r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) * q;
  return r;
}
template <int N>
inline bool isfinite(const Dual<N>& a) {
  bool ok = std::isfinite(a.v);
  for (int k = 0; k < N; ++k) ok = ok && std::isfinite(a.d[k]);
  return ok;
}

}  // namespace mcbf

namespace Eigen {
/// Lets Eigen matrices hold dual numbers (model code builds Eigen vectors of them).
template <int N>
struct NumTraits<mcbf::Dual<N>> : NumTraits<double> {
  using Real = mcbf::Dual<N>;
  using NonInteger = mcbf::Dual<N>;
  using Nested = mcbf::Dual<N>;
  using Literal = mcbf::Dual<N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = N + 1,
    AddCost = N + 1,
    MulCost = 2 * N + 1
  };
};
}  // namespace Eigen
