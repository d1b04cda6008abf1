#pragma once
// Truncated Taylor series (Taylor-mode automatic differentiation) over a scalar type T.
//
// Taylor<T, N> holds the coefficients c_0..c_N of a function of time, a(t) = Σ c_k t^k + O(t^(N+1)),
// so c_k = a^(k)(0) / k!. Arithmetic and the elementary functions below map the series of the
// arguments to the series of the result with the classical recurrences (Griewank & Walther,
// "Evaluating Derivatives", ch. 13): O(N²) work per operation, no allocation, no branches on N.
//
// T is double, or mcbf::Dual<M> to carry M derivative directions through every coefficient.
// Model code templated on its scalar (drift<S>, input_matrix<S>, body_point<S>) runs unchanged on
// Taylor<Dual<M>, N>: that is how mcbf gets Lie derivatives of any barrier without deriving them.

#include <Eigen/Core>
#include <cmath>

#include "mcbf/ad/dual.hpp"

namespace mcbf {

/// A function of time truncated after t^N: coefficients c[k] = a^(k)(0) / k!, k = 0..N.
template <class T, int N>
struct Taylor {
  static_assert(N >= 0, "the order of a Taylor series is >= 0");
  static constexpr int kOrder = N;
  using Scalar = T;

  T c[N + 1] = {};  ///< normalised coefficients: c[k] = k-th derivative / k!

  Taylor() = default;
  /// A constant; implicit so that model code can write S(0.0) and mix in double parameters.
  Taylor(double a) { c[0] = T(a); }  // NOLINT(google-explicit-constructor)

  /// The constant a (whose coefficient type may carry derivative directions).
  static Taylor constant(const T& a) {
    Taylor r;
    r.c[0] = a;
    return r;
  }
  /// a + t: the independent variable shifted to a (used for the time series of a moving obstacle).
  static Taylor variable(const T& a) {
    Taylor r;
    r.c[0] = a;
    if (N >= 1) r.c[1] = T(1.0);
    return r;
  }

  const T& operator[](int k) const { return c[k]; }
  T& operator[](int k) { return c[k]; }
  /// The k-th time derivative at t = 0: k! c_k.
  T derivative(int k) const {
    double f = 1.0;
    for (int i = 2; i <= k; ++i) f *= i;
    return c[k] * f;
  }

  Taylor& operator+=(const Taylor& b) {
    for (int k = 0; k <= N; ++k) c[k] += b.c[k];
    return *this;
  }
  Taylor& operator-=(const Taylor& b) {
    for (int k = 0; k <= N; ++k) c[k] -= b.c[k];
    return *this;
  }
  Taylor& operator+=(double b) {
    c[0] += b;
    return *this;
  }
  Taylor& operator-=(double b) {
    c[0] -= b;
    return *this;
  }
  Taylor& operator*=(double b) {
    for (int k = 0; k <= N; ++k) c[k] *= b;
    return *this;
  }
  Taylor& operator/=(double b) { return *this *= (1.0 / b); }
  Taylor& operator*=(const Taylor& b);
  Taylor& operator/=(const Taylor& b);
};

template <class T, int N>
inline Taylor<T, N> operator+(Taylor<T, N> a, const Taylor<T, N>& b) {
  return a += b;
}
template <class T, int N>
inline Taylor<T, N> operator-(Taylor<T, N> a, const Taylor<T, N>& b) {
  return a -= b;
}
template <class T, int N>
inline Taylor<T, N> operator+(Taylor<T, N> a, double b) {
  return a += b;
}
template <class T, int N>
inline Taylor<T, N> operator-(Taylor<T, N> a, double b) {
  return a -= b;
}
template <class T, int N>
inline Taylor<T, N> operator+(double a, Taylor<T, N> b) {
  return b += a;
}
template <class T, int N>
inline Taylor<T, N> operator-(double a, const Taylor<T, N>& b) {
  Taylor<T, N> r;
  r.c[0] = a - b.c[0];
  for (int k = 1; k <= N; ++k) r.c[k] = -b.c[k];
  return r;
}
template <class T, int N>
inline Taylor<T, N> operator-(const Taylor<T, N>& a) {
  Taylor<T, N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = -a.c[k];
  return r;
}
template <class T, int N>
inline Taylor<T, N> operator+(const Taylor<T, N>& a) {
  return a;
}
template <class T, int N>
inline Taylor<T, N> operator*(Taylor<T, N> a, double b) {
  return a *= b;
}
template <class T, int N>
inline Taylor<T, N> operator*(double a, Taylor<T, N> b) {
  return b *= a;
}
template <class T, int N>
inline Taylor<T, N> operator/(Taylor<T, N> a, double b) {
  return a /= b;
}

/// Cauchy product: c_k = Σ_{i<=k} a_i b_(k-i).
template <class T, int N>
inline Taylor<T, N> operator*(const Taylor<T, N>& a, const Taylor<T, N>& b) {
  Taylor<T, N> r;
  for (int k = 0; k <= N; ++k) {
    T s = a.c[0] * b.c[k];
    for (int i = 1; i <= k; ++i) s += a.c[i] * b.c[k - i];
    r.c[k] = s;
  }
  return r;
}

/// Quotient from r·b = a: r_k = (a_k − Σ_{i<k} r_i b_(k−i)) / b_0.
template <class T, int N>
inline Taylor<T, N> operator/(const Taylor<T, N>& a, const Taylor<T, N>& b) {
  Taylor<T, N> r;
  const T inv = T(1.0) / b.c[0];
  for (int k = 0; k <= N; ++k) {
    T s = a.c[k];
    for (int i = 0; i < k; ++i) s -= r.c[i] * b.c[k - i];
    r.c[k] = s * inv;
  }
  return r;
}
template <class T, int N>
inline Taylor<T, N> operator/(double a, const Taylor<T, N>& b) {
  return Taylor<T, N>(a) / b;
}

template <class T, int N>
inline Taylor<T, N>& Taylor<T, N>::operator*=(const Taylor<T, N>& b) {
  return *this = *this * b;
}
template <class T, int N>
inline Taylor<T, N>& Taylor<T, N>::operator/=(const Taylor<T, N>& b) {
  return *this = *this / b;
}

/// sin and cos together, from s' = a' c, c' = −a' s:
///   k s_k = Σ_{i=1..k} i a_i c_(k−i),  k c_k = −Σ_{i=1..k} i a_i s_(k−i).
template <class T, int N>
inline void sincos(const Taylor<T, N>& a, Taylor<T, N>& s, Taylor<T, N>& c) {
  using mcbf::sincos;
  sincos(a.c[0], s.c[0], c.c[0]);
  constexpr int one = N >= 1 ? 1 : 0;  // a.c[1] whenever the loop runs (N = 0 has none to name)
  for (int k = 1; k <= N; ++k) {
    T ss = a.c[one] * c.c[k - 1];
    T cc = a.c[one] * s.c[k - 1];
    for (int i = 2; i <= k; ++i) {
      ss += (a.c[i] * c.c[k - i]) * double(i);
      cc += (a.c[i] * s.c[k - i]) * double(i);
    }
    s.c[k] = ss * (1.0 / k);
    c.c[k] = cc * (-1.0 / k);
  }
}
template <class T, int N>
inline Taylor<T, N> sin(const Taylor<T, N>& a) {
  Taylor<T, N> s, c;
  sincos(a, s, c);
  return s;
}
template <class T, int N>
inline Taylor<T, N> cos(const Taylor<T, N>& a) {
  Taylor<T, N> s, c;
  sincos(a, s, c);
  return c;
}

/// tan from t' = (1 + t²) a': with q = 1 + t², k t_k = Σ_{i=1..k} i a_i q_(k−i), q_k = Σ_{i<=k} t_i t_(k−i).
template <class T, int N>
inline Taylor<T, N> tan(const Taylor<T, N>& a) {
  using std::tan;
  Taylor<T, N> t, q;
  t.c[0] = tan(a.c[0]);
  q.c[0] = T(1.0) + t.c[0] * t.c[0];
  constexpr int one = N >= 1 ? 1 : 0;  // a.c[1] whenever the loop runs (N = 0 has none to name)
  for (int k = 1; k <= N; ++k) {
    T s = a.c[one] * q.c[k - 1];
    for (int i = 2; i <= k; ++i) s += (a.c[i] * q.c[k - i]) * double(i);
    t.c[k] = s * (1.0 / k);
    T qq = t.c[0] * t.c[k];
    for (int i = 1; i <= k; ++i) qq += t.c[i] * t.c[k - i];
    q.c[k] = qq;
  }
  return t;
}

/// atan from r' (1 + a²) = a': with q = 1 + a², k r_k q_0 = k a_k − Σ_{i=1..k−1} i r_i q_(k−i).
template <class T, int N>
inline Taylor<T, N> atan(const Taylor<T, N>& a) {
  using std::atan;
  const Taylor<T, N> q = 1.0 + a * a;
  Taylor<T, N> r;
  r.c[0] = atan(a.c[0]);
  const T inv = T(1.0) / q.c[0];
  for (int k = 1; k <= N; ++k) {
    T s = a.c[k] * double(k);
    for (int i = 1; i < k; ++i) s -= (r.c[i] * q.c[k - i]) * double(i);
    r.c[k] = s * inv * (1.0 / k);
  }
  return r;
}

/// atan2(y, x) from r' (x² + y²) = x y' − y x'.
template <class T, int N>
inline Taylor<T, N> atan2(const Taylor<T, N>& y, const Taylor<T, N>& x) {
  using std::atan2;
  const Taylor<T, N> q = x * x + y * y;
  Taylor<T, N> r;
  r.c[0] = atan2(y.c[0], x.c[0]);
  const T inv = T(1.0) / q.c[0];
  for (int k = 1; k <= N; ++k) {
    // p_(k−1) = coefficient k−1 of x y' − y x' = Σ_{i<k} (k−i) (x_i y_(k−i) − y_i x_(k−i)).
    T s = (x.c[0] * y.c[k] - y.c[0] * x.c[k]) * double(k);
    for (int i = 1; i < k; ++i) s += (x.c[i] * y.c[k - i] - y.c[i] * x.c[k - i]) * double(k - i);
    for (int i = 1; i < k; ++i) s -= (r.c[i] * q.c[k - i]) * double(i);
    r.c[k] = s * inv * (1.0 / k);
  }
  return r;
}

/// sqrt from r² = a: r_k = (a_k − Σ_{i=1..k−1} r_i r_(k−i)) / (2 r_0).
template <class T, int N>
inline Taylor<T, N> sqrt(const Taylor<T, N>& a) {
  using std::sqrt;
  Taylor<T, N> r;
  r.c[0] = sqrt(a.c[0]);
  const T inv = T(0.5) / r.c[0];
  for (int k = 1; k <= N; ++k) {
    T s = a.c[k];
    for (int i = 1; i < k; ++i) s -= r.c[i] * r.c[k - i];
    r.c[k] = s * inv;
  }
  return r;
}

/// exp from r' = a' r: k r_k = Σ_{i=1..k} i a_i r_(k−i).
template <class T, int N>
inline Taylor<T, N> exp(const Taylor<T, N>& a) {
  using std::exp;
  Taylor<T, N> r;
  r.c[0] = exp(a.c[0]);
  constexpr int one = N >= 1 ? 1 : 0;  // a.c[1] whenever the loop runs (N = 0 has none to name)
  for (int k = 1; k <= N; ++k) {
    T s = a.c[one] * r.c[k - 1];
    for (int i = 2; i <= k; ++i) s += (a.c[i] * r.c[k - i]) * double(i);
    r.c[k] = s * (1.0 / k);
  }
  return r;
}

/// log from r' a = a': k r_k a_0 = k a_k − Σ_{i=1..k−1} i r_i a_(k−i).
template <class T, int N>
inline Taylor<T, N> log(const Taylor<T, N>& a) {
  using std::log;
  Taylor<T, N> r;
  r.c[0] = log(a.c[0]);
  const T inv = T(1.0) / a.c[0];
  for (int k = 1; k <= N; ++k) {
    T s = a.c[k] * double(k);
    for (int i = 1; i < k; ++i) s -= (r.c[i] * a.c[k - i]) * double(i);
    r.c[k] = s * inv * (1.0 / k);
  }
  return r;
}

/// a² (one Cauchy product, exploiting symmetry is not worth the code at these orders).
template <class T, int N>
inline Taylor<T, N> square(const Taylor<T, N>& a) {
  return a * a;
}

// Comparisons look at the value of the constant term (branches in model code follow the value).
template <class T, int N>
inline bool operator<(const Taylor<T, N>& a, const Taylor<T, N>& b) {
  return a.c[0] < b.c[0];
}
template <class T, int N>
inline bool operator>(const Taylor<T, N>& a, const Taylor<T, N>& b) {
  return a.c[0] > b.c[0];
}

}  // namespace mcbf

namespace Eigen {
/// Lets Eigen matrices hold Taylor series (the models build Eigen vectors of their scalar).
template <class T, int N>
struct NumTraits<mcbf::Taylor<T, N>> : NumTraits<double> {
  using Real = mcbf::Taylor<T, N>;
  using NonInteger = mcbf::Taylor<T, N>;
  using Nested = mcbf::Taylor<T, N>;
  using Literal = mcbf::Taylor<T, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (N + 1) * 2,
    AddCost = (N + 1) * 2,
    MulCost = (N + 1) * (N + 2),
  };
};
}  // namespace Eigen
