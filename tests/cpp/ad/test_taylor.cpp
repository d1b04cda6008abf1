// Taylor-mode AD: every operation against known series and against identities that pair
// different recurrences (exp∘log, atan∘tan, sin² + cos², sqrt², atan2(sin, cos)), and the dual
// parts against finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "mcbf/ad/dual.hpp"
#include "mcbf/ad/taylor.hpp"

namespace {

using mcbf::Dual;
using mcbf::Taylor;
constexpr int N = 6;
using T = Taylor<double, N>;

T variable(double a) { return T::variable(a); }  // a + t

double factorial(int k) {
  double f = 1;
  for (int i = 2; i <= k; ++i) f *= i;
  return f;
}

void expect_series(const T& s, const double* expected, double tol, const char* what) {
  for (int k = 0; k <= N; ++k) EXPECT_NEAR(s.c[k], expected[k], tol) << what << " coefficient " << k;
}

TEST(Taylor, KnownSeriesAtZero) {
  const T t = variable(0.0);
  const double sin_c[] = {0, 1, 0, -1.0 / 6, 0, 1.0 / 120, 0};
  const double cos_c[] = {1, 0, -0.5, 0, 1.0 / 24, 0, -1.0 / 720};
  const double exp_c[] = {1, 1, 0.5, 1.0 / 6, 1.0 / 24, 1.0 / 120, 1.0 / 720};
  const double tan_c[] = {0, 1, 0, 1.0 / 3, 0, 2.0 / 15, 0};
  const double atan_c[] = {0, 1, 0, -1.0 / 3, 0, 1.0 / 5, 0};
  const double log1p_c[] = {0, 1, -0.5, 1.0 / 3, -0.25, 0.2, -1.0 / 6};
  const double sqrt1p_c[] = {1, 0.5, -0.125, 1.0 / 16, -5.0 / 128, 7.0 / 256, -21.0 / 1024};
  const double inv1p_c[] = {1, -1, 1, -1, 1, -1, 1};
  expect_series(sin(t), sin_c, 1e-15, "sin");
  expect_series(cos(t), cos_c, 1e-15, "cos");
  expect_series(exp(t), exp_c, 1e-15, "exp");
  expect_series(tan(t), tan_c, 1e-15, "tan");
  expect_series(atan(t), atan_c, 1e-15, "atan");
  expect_series(log(1.0 + t), log1p_c, 1e-15, "log");
  expect_series(sqrt(1.0 + t), sqrt1p_c, 1e-15, "sqrt");
  expect_series(1.0 / (1.0 + t), inv1p_c, 1e-15, "division");
  expect_series(atan2(t, T(1.0)), atan_c, 1e-15, "atan2");
}

// A non-trivial inner series a(t) with all coefficients non-zero.
T inner(double a0) {
  T a;
  const double c[] = {a0, 0.7, -0.3, 0.25, 0.1, -0.05, 0.02};
  for (int k = 0; k <= N; ++k) a.c[k] = c[k];
  return a;
}

void expect_same(const T& x, const T& y, double tol, const char* what) {
  for (int k = 0; k <= N; ++k)
    EXPECT_NEAR(x.c[k], y.c[k], tol * (1 + std::fabs(y.c[k]))) << what << " coefficient " << k;
}

TEST(Taylor, IdentitiesPairDifferentRecurrences) {
  for (double a0 : {-1.1, -0.3, 0.2, 0.9}) {
    const T a = inner(a0);
    expect_same(sin(a) * sin(a) + cos(a) * cos(a), T(1.0), 1e-14, "sin^2+cos^2");
    expect_same(tan(a), sin(a) / cos(a), 1e-13, "tan = sin/cos");
    expect_same(atan(tan(a)), a, 1e-13, "atan(tan)");
    expect_same(atan2(sin(a), cos(a)), a, 1e-13, "atan2(sin, cos)");
    expect_same(atan2(3.0 * sin(a), 3.0 * cos(a)), a, 1e-13, "atan2 scaled");
    const T p = 2.0 + a * a;  // positive
    expect_same(exp(log(p)), p, 1e-13, "exp(log)");
    expect_same(sqrt(p) * sqrt(p), p, 1e-13, "sqrt^2");
    expect_same((p / a) * a, p, 1e-12, "division");
    expect_same(log(p * p), 2.0 * log(p), 1e-13, "log of square");
  }
}

// The k-th derivative of g(a(t)) at 0 by central finite differences of the scalar composite,
// compared with k! c_k for low orders (an independent check of the chain rule per coefficient).
TEST(Taylor, LowOrdersAgreeWithFiniteDifferences) {
  const T a = inner(0.4);
  auto a_of = [&](double t) {
    double s = 0, tk = 1;
    for (int k = 0; k <= N; ++k, tk *= t) s += a.c[k] * tk;
    return s;
  };
  auto g = [](double x) { return std::tan(x) * std::exp(x) / std::sqrt(2 + x * x) + std::atan(x); };
  const T s = tan(a) * exp(a) / sqrt(2.0 + a * a) + atan(a);
  const double e = 1e-3;
  const double f1 = (g(a_of(e)) - g(a_of(-e))) / (2 * e);
  const double f2 = (g(a_of(e)) - 2 * g(a_of(0)) + g(a_of(-e))) / (e * e);
  const double f3 = (g(a_of(2 * e)) - 2 * g(a_of(e)) + 2 * g(a_of(-e)) - g(a_of(-2 * e))) / (2 * e * e * e);
  EXPECT_NEAR(s.derivative(1), f1, 1e-5);
  EXPECT_NEAR(s.derivative(2), f2, 1e-4);
  EXPECT_NEAR(s.derivative(3), f3, 1e-3);
  EXPECT_DOUBLE_EQ(s.derivative(3), s.c[3] * factorial(3));
}

// Dual coefficients: the derivative parts equal finite differences in the seeded parameter.
TEST(Taylor, DualCoefficientsCarryParameterDerivatives) {
  using D = Dual<2>;
  using TD = Taylor<D, 4>;
  auto build = [](double p, double q, TD* out_dual) {
    // a(t) = p + q t + 0.3 t^2, b = sin(a) * atan(a q) + sqrt(1 + a^2)
    TD a;
    a.c[0] = out_dual ? D::variable(p, 0) : D(p);
    a.c[1] = out_dual ? D::variable(q, 1) : D(q);
    a.c[2] = D(0.3);
    TD qq = TD::constant(out_dual ? D::variable(q, 1) : D(q));
    TD b = sin(a) * atan(a * qq) + sqrt(1.0 + a * a);
    if (out_dual) *out_dual = b;
    return b;
  };
  TD b;
  build(0.5, -0.8, &b);
  const double e = 1e-6;
  for (int k = 0; k <= 4; ++k) {
    const double dp = (build(0.5 + e, -0.8, nullptr).c[k].v - build(0.5 - e, -0.8, nullptr).c[k].v) / (2 * e);
    const double dq = (build(0.5, -0.8 + e, nullptr).c[k].v - build(0.5, -0.8 - e, nullptr).c[k].v) / (2 * e);
    EXPECT_NEAR(b.c[k].d[0], dp, 1e-8) << k;
    EXPECT_NEAR(b.c[k].d[1], dq, 1e-8) << k;
  }
}

TEST(Dual, ElementaryFunctionsAgreeWithFiniteDifferences) {
  using D = Dual<1>;
  const double x = 0.37, e = 1e-6;
  auto fd = [&](auto f) { return (f(x + e) - f(x - e)) / (2 * e); };
  const D v = D::variable(x, 0);
  EXPECT_NEAR(sin(v).d[0], fd([](double y) { return std::sin(y); }), 1e-9);
  EXPECT_NEAR(cos(v).d[0], fd([](double y) { return std::cos(y); }), 1e-9);
  EXPECT_NEAR(tan(v).d[0], fd([](double y) { return std::tan(y); }), 1e-9);
  EXPECT_NEAR(atan(v).d[0], fd([](double y) { return std::atan(y); }), 1e-9);
  EXPECT_NEAR(sqrt(v).d[0], fd([](double y) { return std::sqrt(y); }), 1e-9);
  EXPECT_NEAR(exp(v).d[0], fd([](double y) { return std::exp(y); }), 1e-9);
  EXPECT_NEAR(log(v).d[0], fd([](double y) { return std::log(y); }), 1e-9);
  EXPECT_NEAR((1.0 / v).d[0], fd([](double y) { return 1 / y; }), 1e-6);
  EXPECT_NEAR(atan2(v, D(0.8)).d[0], fd([](double y) { return std::atan2(y, 0.8); }), 1e-9);
  EXPECT_NEAR(atan2(D(0.8), v).d[0], fd([](double y) { return std::atan2(0.8, y); }), 1e-9);
  EXPECT_NEAR((v * v / (2.0 - v)).d[0], fd([](double y) { return y * y / (2 - y); }), 1e-8);
}

}  // namespace
