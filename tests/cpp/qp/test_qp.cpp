// Tests of mcbf::QpSolver (Goldfarb–Idnani): KKT conditions on every solve of a randomised
// test set (with degenerate families), statuses for infeasible and invalid input, warm start and
// factorisation reuse giving the same answers, and zero heap allocations in solve().
// The cross-check against quadprog and DAQP is in tests/python/oracle/test_qp_random.py.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "allocation_counter.hpp"
#include "mcbf/qp/solver.hpp"

namespace {

using mcbf::QpProblem;
using mcbf::QpSettings;
using mcbf::QpSide;
using mcbf::QpSolver;
using mcbf::QpStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kN = 20;
constexpr int kM = 100;
using Problem = QpProblem<kN, kM>;
using Solver = QpSolver<kN, kM>;

// ---------- KKT check, independent of the solver's internals ----------

struct Kkt {
  double stationarity = 0, primal = 0, dual_sign = 0, complementarity = 0;
  double worst() const { return std::fmax(std::fmax(stationarity, primal), std::fmax(dual_sign, complementarity)); }
};

// Relative residuals of  Hx + g + y_b + Cᵀy_r = 0,  lb <= x <= ub,  l <= Cx <= u,
// y >= 0 only on an active upper side, y <= 0 only on an active lower side.
template <int N, int M>
Kkt kkt(const QpProblem<N, M>& p, const QpSolver<N, M>& s) {
  const int n = p.num_vars, m = p.num_rows;
  const Eigen::VectorXd x = s.solution().head(n);
  const Eigen::MatrixXd H = p.H.topLeftCorner(n, n);
  const Eigen::MatrixXd C = p.C.topLeftCorner(m, n);
  const Eigen::VectorXd yb = s.bound_multipliers().head(n);
  const Eigen::VectorXd yr = s.row_multipliers().head(m);
  Kkt k;
  const Eigen::VectorXd grad = H * x + p.g.head(n);
  const double scale = 1.0 + grad.cwiseAbs().maxCoeff() + p.g.head(n).cwiseAbs().maxCoeff();
  k.stationarity = (grad + yb + C.transpose() * yr).cwiseAbs().maxCoeff() / scale;
  auto side_check = [&](double v, double lo, double hi, double y, double row_scale) {
    const double rs = 1.0 + row_scale * (1.0 + x.cwiseAbs().maxCoeff());
    k.primal = std::fmax(k.primal, std::fmax(lo - v, v - hi) / rs);
    if (y > 0) {
      if (!std::isfinite(hi)) k.dual_sign = kInf;
      else k.complementarity = std::fmax(k.complementarity, y * std::fabs(hi - v) / scale);
    }
    if (y < 0) {
      if (!std::isfinite(lo)) k.dual_sign = kInf;
      else k.complementarity = std::fmax(k.complementarity, -y * std::fabs(v - lo) / scale);
    }
  };
  for (int i = 0; i < n; ++i) side_check(x[i], p.lb[i], p.ub[i], yb[i], 1.0);
  const Eigen::VectorXd cx = C * x;
  for (int j = 0; j < m; ++j) side_check(cx[j], p.l[j], p.u[j], yr[j], C.row(j).cwiseAbs().maxCoeff());
  return k;
}

// ---------- random problems ----------

class Generator {
 public:
  explicit Generator(unsigned seed) : rng_(seed) {}
  double normal() { return normal_(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool chance(double p) { return uniform(0, 1) < p; }

  // SPD with eigenvalues in [1e-2, 1e2].
  void hessian(Problem& p) {
    const int n = p.num_vars;
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::MatrixXd Q = qr.householderQ();
    Eigen::VectorXd eig(n);
    for (int i = 0; i < n; ++i) eig[i] = std::pow(10.0, uniform(-2, 2));
    const Eigen::MatrixXd H = Q * eig.asDiagonal() * Q.transpose();
    p.H.setZero();
    p.H.topLeftCorner(n, n) = 0.5 * (H + H.transpose());
  }

  // Feasible around x0, minimiser pushed out by `push`.
  Eigen::VectorXd base(Problem& p, int n, int m, double push) {
    p = Problem{};
    p.num_vars = n;
    p.num_rows = m;
    hessian(p);
    Eigen::VectorXd x0(n), target(n);
    for (int i = 0; i < n; ++i) x0[i] = normal();
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < n; ++i) p.C(j, i) = normal();
      const double s = p.C.row(j).head(n).dot(x0);
      p.l[j] = chance(0.25) ? -kInf : s - uniform(0.05, 1.0);
      p.u[j] = chance(0.25) ? kInf : s + uniform(0.05, 1.0);
    }
    for (int i = 0; i < n; ++i) {
      p.lb[i] = chance(0.2) ? -kInf : x0[i] - uniform(0.1, 2.0);
      p.ub[i] = chance(0.2) ? kInf : x0[i] + uniform(0.1, 2.0);
      target[i] = x0[i] + push * normal();
    }
    p.g.head(n) = -p.H.topLeftCorner(n, n) * target;
    return x0;
  }

  // One of several families; all are feasible.
  void feasible(Problem& p, int family) {
    const int n = integer(3, kN);
    switch (family) {
      case 0: base(p, n, integer(0, kM), 3.0); break;
      case 1: {  // duplicated and rescaled rows
        const int m0 = integer(5, 50);
        base(p, n, m0, 3.0);
        const int extra = integer(1, kM - m0);
        for (int k = 0; k < extra; ++k) {
          const int src = integer(0, m0 - 1);
          const double f = chance(0.5) ? 1.0 : std::pow(10.0, uniform(-3, 3));
          p.C.row(m0 + k) = f * p.C.row(src);
          p.l[m0 + k] = f * p.l[src];
          p.u[m0 + k] = f * p.u[src];
        }
        p.num_rows = m0 + extra;
        break;
      }
      case 2: {  // equalities, fixed variables, duplicated equalities
        const int m = integer(n, 60);
        const Eigen::VectorXd x0 = base(p, n, m, 3.0);
        const int neq = integer(1, n / 2);
        for (int j = 0; j < neq; ++j) p.l[j] = p.u[j] = p.C.row(j).head(n).dot(x0);
        for (int i = 0; i < n - neq - 1; ++i)
          if (chance(0.2)) p.lb[i] = p.ub[i] = x0[i];
        const int dup = integer(0, neq);
        for (int k = 0; k < dup && m + k < kM; ++k) {
          const double f = std::pow(10.0, uniform(-2, 2));
          p.C.row(m + k) = f * p.C.row(k);
          p.l[m + k] = p.u[m + k] = f * p.l[k];
          ++p.num_rows;
        }
        break;
      }
      case 3: {  // all-zero rows that hold
        const int m = integer(1, 80);
        base(p, n, m, 3.0);
        for (int j = 0; j < m; ++j)
          if (chance(0.2)) {
            p.C.row(j).setZero();
            p.l[j] = chance(0.5) ? -kInf : -uniform(0, 1);
            p.u[j] = chance(0.5) ? kInf : uniform(0, 1);
          }
        break;
      }
      case 4: {  // badly scaled rows
        const int m = integer(1, kM);
        base(p, n, m, 3.0);
        for (int j = 0; j < m; ++j) {
          const double f = std::pow(10.0, uniform(-6, 6));
          p.C.row(j) *= f;
          p.l[j] *= f;
          p.u[j] *= f;
        }
        break;
      }
      case 5: {  // degenerate vertex: m > n rows through the optimum
        const int m = integer(n + 1, std::min(kM, 3 * n + 10));
        p = Problem{};
        p.num_vars = n;
        p.num_rows = m;
        hessian(p);
        Eigen::VectorXd xs(n), axis(n);
        for (int i = 0; i < n; ++i) {
          xs[i] = normal();
          axis[i] = normal();
        }
        axis.normalize();
        Eigen::VectorXd grad = -p.H.topLeftCorner(n, n) * xs;
        for (int j = 0; j < m; ++j) {
          Eigen::VectorXd c(n);
          for (int i = 0; i < n; ++i) c[i] = normal();
          c += (std::fabs(c.dot(axis)) + 0.5) * axis;
          p.C.row(j).head(n) = c.transpose();
          p.l[j] = c.dot(xs);
          if (chance(0.7)) grad += uniform(0.1, 1.0) * c;
        }
        p.g.head(n) = grad;
        break;
      }
      default: {  // many active: tight intervals, far minimiser
        const int m = integer(10, kM);
        const Eigen::VectorXd x0 = base(p, n, m, 50.0);
        for (int j = 0; j < m; ++j) {
          const double s = p.C.row(j).head(n).dot(x0);
          p.l[j] = s - uniform(0, 0.05);
          p.u[j] = s + uniform(0, 0.05);
        }
      }
    }
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// ---------- tests ----------

TEST(QpSolver, HandSolvedExample) {
  // min ½|x|² − 2x1 − 2x2  s.t.  x1 + x2 <= 1:  x = (½, ½), y = 3/2 on the upper side;
  // with the bound x1 <= 0.2 as well: x = (0.2, 0.8), row multiplier 1.2, bound multiplier 0.6.
  QpProblem<2, 1> p;
  p.g << -2, -2;
  p.num_rows = 1;
  p.C << 1, 1;
  p.u << 1;
  QpSolver<2, 1> s;
  ASSERT_EQ(s.solve(p), QpStatus::kOptimal);
  EXPECT_NEAR(s.solution()[0], 0.5, 1e-14);
  EXPECT_NEAR(s.solution()[1], 0.5, 1e-14);
  EXPECT_NEAR(s.row_multipliers()[0], 1.5, 1e-14);
  EXPECT_EQ(s.row_side(0), QpSide::kUpper);
  EXPECT_NEAR(s.objective(), 0.25 - 2.0, 1e-14);
  p.ub[0] = 0.2;
  ASSERT_EQ(s.solve(p), QpStatus::kOptimal);
  EXPECT_NEAR(s.solution()[0], 0.2, 1e-14);
  EXPECT_NEAR(s.solution()[1], 0.8, 1e-14);
  EXPECT_NEAR(s.row_multipliers()[0], 1.2, 1e-14);
  EXPECT_NEAR(s.bound_multipliers()[0], 0.6, 1e-14);
  EXPECT_EQ(s.bound_side(0), QpSide::kUpper);
  EXPECT_EQ(s.num_active(), 2);
  // Lower sides carry negative multipliers: x >= (1, 1) with the minimiser at (0, 0).
  QpProblem<2, 0> q;
  q.lb << 1, 1;
  QpSolver<2, 0> t;
  ASSERT_EQ(t.solve(q), QpStatus::kOptimal);
  EXPECT_NEAR(t.bound_multipliers()[0], -1.0, 1e-14);
  EXPECT_EQ(t.bound_side(1), QpSide::kLower);
}

TEST(QpSolver, KktHoldsOnEveryRandomSolve) {
  Generator gen(12345);
  auto p = std::make_unique<Problem>();
  auto s = std::make_unique<Solver>();
  const int families = 7, per_family = 300;
  double worst[families] = {};
  for (int f = 0; f < families; ++f)
    for (int t = 0; t < per_family; ++t) {
      gen.feasible(*p, f);
      s->reset_warm_start();
      ASSERT_EQ(s->solve(*p), QpStatus::kOptimal) << "family " << f << " trial " << t;
      const Kkt k = kkt(*p, *s);
      worst[f] = std::fmax(worst[f], k.worst());
      ASSERT_LT(k.stationarity, 1e-9) << "family " << f << " trial " << t;
      ASSERT_LT(k.primal, 1e-9) << "family " << f << " trial " << t;
      ASSERT_EQ(k.dual_sign, 0.0) << "family " << f << " trial " << t;
      ASSERT_LT(k.complementarity, 1e-9) << "family " << f << " trial " << t;
      // The objective reported is the objective at the solution.
      const int n = p->num_vars;
      const Eigen::VectorXd x = s->solution().head(n);
      const double obj = 0.5 * x.dot(p->H.topLeftCorner(n, n) * x) + p->g.head(n).dot(x);
      ASSERT_NEAR(s->objective(), obj, 1e-9 * (1 + std::fabs(obj)));
    }
  for (int f = 0; f < families; ++f) std::printf("family %d: worst relative KKT residual %.2e\n", f, worst[f]);
}

TEST(QpSolver, WarmStartAndFactorisationReuseGiveTheColdAnswer) {
  // A sequence of slowly changing problems (as in a control loop), plus guesses from an
  // unrelated problem: warm answers equal cold answers; warm needs fewer iterations overall.
  Generator gen(777);
  auto p = std::make_unique<Problem>();
  auto cold = std::make_unique<Solver>(QpSettings{200, 1e-9, false});
  auto warm = std::make_unique<Solver>();
  auto reuse = std::make_unique<Solver>();
  mcbf::QpFactorization<kN> factor;
  long cold_iters = 0, warm_iters = 0;
  for (int seq = 0; seq < 20; ++seq) {
    gen.feasible(*p, seq % 2 == 0 ? 0 : 6);
    ASSERT_TRUE(factor.compute(p->H, p->num_vars));
    const Eigen::VectorXd g0 = p->g.head(p->num_vars);
    for (int step = 0; step < 25; ++step) {
      for (int i = 0; i < p->num_vars; ++i) p->g[i] = g0[i] * (1.0 + 0.02 * step) + 0.05 * gen.normal();
      ASSERT_EQ(cold->solve(*p), QpStatus::kOptimal);
      ASSERT_EQ(warm->solve(*p), QpStatus::kOptimal);
      ASSERT_EQ(reuse->solve(*p, factor), QpStatus::kOptimal);
      cold_iters += cold->iterations();
      warm_iters += warm->iterations();
      const double nx = 1.0 + cold->solution().head(p->num_vars).norm();
      EXPECT_LT((warm->solution() - cold->solution()).head(p->num_vars).norm(), 1e-9 * nx);
      EXPECT_LT((reuse->solution() - cold->solution()).head(p->num_vars).norm(), 1e-9 * nx);
      EXPECT_NEAR(reuse->objective(), cold->objective(), 1e-9 * (1 + std::fabs(cold->objective())));
      EXPECT_LT(kkt(*p, *warm).worst(), 1e-9);
    }
  }
  EXPECT_LT(warm_iters, cold_iters);
  std::printf("iterations over the sequences: cold %ld, warm %ld\n", cold_iters, warm_iters);
}

TEST(QpSolver, OnlyTheTopLeftBlocksAreRead) {
  Generator gen(5);
  Problem p;
  gen.feasible(p, 0);
  p.num_rows = std::min(p.num_rows, 50);
  Solver a, b;
  ASSERT_EQ(a.solve(p), QpStatus::kOptimal);
  Problem q = p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = p.num_vars; i < kN; ++i) {
    q.H.row(i).setConstant(nan);
    q.H.col(i).setConstant(nan);
    q.g[i] = q.lb[i] = q.ub[i] = nan;
    q.C.col(i).setConstant(nan);
  }
  for (int j = p.num_rows; j < kM; ++j) {
    q.C.row(j).setConstant(nan);
    q.l[j] = q.u[j] = nan;
  }
  ASSERT_EQ(b.solve(q), QpStatus::kOptimal);
  EXPECT_EQ((a.solution() - b.solution()).head(p.num_vars).norm(), 0.0);
}

TEST(QpSolver, SkewPartOfHIsIgnored) {
  Generator gen(8);
  Problem p;
  gen.feasible(p, 6);
  Problem q = p;
  for (int i = 0; i < p.num_vars; ++i)
    for (int j = 0; j < i; ++j) {
      const double k = gen.normal();
      q.H(i, j) += k;
      q.H(j, i) -= k;
    }
  Solver a, b;
  ASSERT_EQ(a.solve(p), QpStatus::kOptimal);
  ASSERT_EQ(b.solve(q), QpStatus::kOptimal);
  EXPECT_LT((a.solution() - b.solution()).head(p.num_vars).norm(), 1e-9);
}

TEST(QpSolver, InfeasibleProblemsAreReported) {
  QpSolver<3, 4> s;
  QpProblem<3, 4> p;
  p.num_rows = 2;  // x1 + x2 >= 1 and x1 + x2 <= 0 (the same row, disjoint intervals)
  p.C.row(0) << 1, 1, 0;
  p.C.row(1) << 2, 2, 0;
  p.l[0] = 1;
  p.u[1] = 0;
  EXPECT_EQ(s.solve(p), QpStatus::kInfeasible);
  EXPECT_EQ(s.blocking_constraint().kind, mcbf::QpConstraintKind::kRow);
  EXPECT_TRUE(std::isnan(s.objective()));

  p = QpProblem<3, 4>{};  // a box and a row out of reach
  p.lb.setConstant(-1);
  p.ub.setConstant(1);
  p.num_rows = 1;
  p.C.row(0) << 1, -1, 1;
  p.l[0] = 3.5;
  EXPECT_EQ(s.solve(p), QpStatus::kInfeasible);

  p = QpProblem<3, 4>{};  // an all-zero row that cannot hold: 0 >= 1
  p.num_rows = 2;
  p.C.row(0) << 1, 0, 0;
  p.C.row(1).setZero();
  p.l[1] = 1;
  EXPECT_EQ(s.solve(p), QpStatus::kInfeasible);
  EXPECT_EQ(s.blocking_constraint().index, 1);

  p = QpProblem<3, 4>{};  // x1 fixed at 1 and a dependent equality asking x1 = 2
  p.lb[0] = p.ub[0] = 1;
  p.num_rows = 1;
  p.C.row(0) << 3, 0, 0;
  p.l[0] = p.u[0] = 6;
  EXPECT_EQ(s.solve(p), QpStatus::kInfeasible);
  p.l[0] = p.u[0] = 3;  // consistent: the dependent equality is redundant
  ASSERT_EQ(s.solve(p), QpStatus::kOptimal);
  EXPECT_NEAR(s.solution()[0], 1.0, 1e-15);
  EXPECT_EQ(s.row_side(0), QpSide::kEquality);

  // Warm start from an active set that the next (infeasible) problem cannot hold.
  QpSolver<3, 4> w;
  p = QpProblem<3, 4>{};
  p.g << -5, -5, 0;
  p.num_rows = 2;
  p.C.row(0) << 1, 1, 0;
  p.C.row(1) << 1, 0, 0;
  p.u[0] = 1;
  p.u[1] = 0.25;
  ASSERT_EQ(w.solve(p), QpStatus::kOptimal);
  p.l[0] = 0.9;
  p.C.row(1) << -1, -1, 0;  // now: x1 + x2 in [0.9, 1] and x1 + x2 >= -0.25 ... still feasible
  ASSERT_EQ(w.solve(p), QpStatus::kOptimal);
  p.u[1] = -1.5;  // −(x1 + x2) <= −1.5: x1 + x2 >= 1.5 contradicts x1 + x2 <= 1
  EXPECT_EQ(w.solve(p), QpStatus::kInfeasible);
}

TEST(QpSolver, InvalidInputIsAStatusNotACrash) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  QpSolver<3, 2> s;
  QpProblem<3, 2> good;
  good.num_rows = 1;
  good.C.row(0) << 1, 2, 3;
  good.u[0] = 1;
  ASSERT_EQ(s.solve(good), QpStatus::kOptimal);
  auto expect_invalid = [&](const QpProblem<3, 2>& p, const char* what) {
    EXPECT_EQ(s.solve(p), QpStatus::kInvalidInput) << what;
    EXPECT_TRUE(std::isnan(s.objective())) << what;
  };
  auto p = good;
  p.H(1, 1) = nan;
  expect_invalid(p, "NaN in H");
  p = good;
  p.H(0, 0) = -1;
  expect_invalid(p, "H indefinite");
  p = good;
  p.H.setZero();
  expect_invalid(p, "H zero");
  p = good;
  p.H << 1, 1, 0, 1, 1, 0, 0, 0, 1;
  expect_invalid(p, "H singular");
  p = good;
  p.g[2] = kInf;
  expect_invalid(p, "inf in g");
  p = good;
  p.C(0, 1) = nan;
  expect_invalid(p, "NaN in C");
  p = good;
  p.lb[0] = 1;
  p.ub[0] = 0;
  expect_invalid(p, "lb > ub");
  p = good;
  p.lb[0] = nan;
  expect_invalid(p, "NaN lb");
  p = good;
  p.lb[0] = kInf;
  expect_invalid(p, "lb = +inf");
  p = good;
  p.l[0] = 2;
  expect_invalid(p, "l > u");
  p = good;
  p.u[0] = nan;
  expect_invalid(p, "NaN u");
  p = good;
  p.num_vars = 0;
  expect_invalid(p, "num_vars 0");
  p = good;
  p.num_vars = 4;
  expect_invalid(p, "num_vars > max");
  p = good;
  p.num_rows = 3;
  expect_invalid(p, "num_rows > max");
  p = good;
  p.num_rows = -1;
  expect_invalid(p, "num_rows < 0");
  mcbf::QpFactorization<3> f;
  EXPECT_FALSE(f.compute(good.H, 4));
  EXPECT_EQ(s.solve(good, f), QpStatus::kInvalidInput) << "invalid factorisation";
  ASSERT_TRUE(f.compute(good.H, 2));
  EXPECT_EQ(s.solve(good, f), QpStatus::kInvalidInput) << "factorisation of another size";
  // And the solver is still usable afterwards.
  EXPECT_EQ(s.solve(good), QpStatus::kOptimal);
}

TEST(QpSolver, BadSettingsThrowAtConstructionNamingTheKey) {
  auto message = [](const QpSettings& st) {
    try {
      QpSolver<2, 1> s(st);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(QpSettings{0, 1e-9, true}).find("max_iterations"), std::string::npos);
  EXPECT_NE(message(QpSettings{10, -1.0, true}).find("tolerance"), std::string::npos);
  EXPECT_NE(message(QpSettings{10, std::numeric_limits<double>::quiet_NaN(), true}).find("tolerance"),
            std::string::npos);
  EXPECT_EQ(message(QpSettings{}), "");
}

TEST(QpSolver, IterationLimitIsReported) {
  Generator gen(99);
  Problem p;
  gen.feasible(p, 6);  // many active constraints
  Solver full;
  ASSERT_EQ(full.solve(p), QpStatus::kOptimal);
  ASSERT_GT(full.iterations(), 2);
  Solver capped(QpSettings{2, 1e-9, false});
  EXPECT_EQ(capped.solve(p), QpStatus::kIterationLimit);
  EXPECT_EQ(capped.iterations(), 2);
}

TEST(QpSolver, NoHeapAllocationInSolve) {
  ASSERT_TRUE(mcbf::test::counts_malloc()) << "the counter must see malloc for this test to mean anything";
  Generator gen(4242);
  auto problems = std::make_unique<Problem[]>(7 * 20);
  for (int k = 0; k < 7 * 20; ++k) gen.feasible(problems[k], k % 7);
  auto solver = std::make_unique<Solver>();
  auto factor = std::make_unique<mcbf::QpFactorization<kN>>();
  QpProblem<3, 16> small;
  small.num_rows = 16;
  for (int j = 0; j < 16; ++j) {
    small.C.row(j) << gen.normal(), gen.normal(), gen.normal();
    small.u[j] = gen.uniform(0.1, 1.0);
  }
  small.g << 3, -2, 1;
  small.lb.setConstant(-1);
  small.ub.setConstant(1);
  auto small_solver = std::make_unique<QpSolver<3, 16>>();
  Problem infeasible = problems[0];
  infeasible.lb[0] = 1;
  infeasible.ub[0] = 1;
  infeasible.num_rows = 1;
  infeasible.C.row(0).setZero();
  infeasible.C(0, 0) = 1;
  infeasible.l[0] = infeasible.u[0] = 2;
  Problem invalid = problems[0];
  invalid.H(0, 0) = std::numeric_limits<double>::quiet_NaN();

  mcbf::test::AllocationCounter counter;
  int optimal = 0;
  for (int rep = 0; rep < 2; ++rep)  // the second pass warm-starts from the first
    for (int k = 0; k < 7 * 20; ++k) {
      optimal += solver->solve(problems[k]) == QpStatus::kOptimal;
      factor->compute(problems[k].H, problems[k].num_vars);
      optimal += solver->solve(problems[k], *factor) == QpStatus::kOptimal;
    }
  for (int rep = 0; rep < 10; ++rep) optimal += small_solver->solve(small) == QpStatus::kOptimal;
  const QpStatus st_inf = solver->solve(infeasible);
  const QpStatus st_inv = solver->solve(invalid);
  const std::size_t allocations = counter.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(optimal, 2 * 2 * 7 * 20 + 10);
  EXPECT_EQ(st_inf, QpStatus::kInfeasible);
  EXPECT_EQ(st_inv, QpStatus::kInvalidInput);
}

TEST(QpSolver, StatusNames) {
  EXPECT_STREQ(mcbf::to_string(QpStatus::kOptimal), "optimal");
  EXPECT_STREQ(mcbf::to_string(QpStatus::kInfeasible), "infeasible");
  EXPECT_STREQ(mcbf::to_string(QpStatus::kIterationLimit), "iteration_limit");
  EXPECT_STREQ(mcbf::to_string(QpStatus::kNumericalFailure), "numerical_failure");
  EXPECT_STREQ(mcbf::to_string(QpStatus::kInvalidInput), "invalid_input");
}

}  // namespace
