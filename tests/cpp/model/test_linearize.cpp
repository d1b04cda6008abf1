// The discrete LTV model of eq. (26_3): its definition from finite differences of F (not from
// jacobians()), the paper's closed-form A_k / B_k / corrected C_k, statuses and no allocation.

#include "allocation_counter.hpp"  // first: it replaces the global allocator for this executable

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "mcbf/model/linearize.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

using mcbf::LinearizeStatus;
using mcbf::Msttr;
using mcbf::Ssttr;

template <class Model>
void expect_definition(const Model& model, const typename Model::State& xr, const typename Model::Input& ur,
                       double ts) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  const mcbf::DiscreteLtv<Model> ltv = mcbf::linearize(model, xr, ur, ts);
  // A − I and B from central differences of F itself.
  for (int j = 0; j < Model::kNx; ++j) {
    const double h = 1e-6 * (1 + std::abs(xr[j]));
    State xp = xr, xm = xr;
    xp[j] += h;
    xm[j] -= h;
    const State col = (model.template dynamics<double>(xp, ur) - model.template dynamics<double>(xm, ur)) / (2 * h);
    for (int i = 0; i < Model::kNx; ++i) EXPECT_NEAR(ltv.A(i, j), (i == j ? 1.0 : 0.0) + col[i] * ts, 1e-7);
  }
  for (int j = 0; j < Model::kNu; ++j) {
    const double h = 1e-6 * (1 + std::abs(ur[j]));
    Input up = ur, um = ur;
    up[j] += h;
    um[j] -= h;
    const State col = (model.template dynamics<double>(xr, up) - model.template dynamics<double>(xr, um)) / (2 * h);
    for (int i = 0; i < Model::kNx; ++i) EXPECT_NEAR(ltv.B(i, j), col[i] * ts, 1e-7);
  }
  // At the reference point the LTV model is the forward-Euler step of F: that pins c.
  const State euler = xr + ts * model.template dynamics<double>(xr, ur);
  EXPECT_LT((ltv.predict(xr, ur) - euler).norm(), 1e-12 * (1 + xr.norm()));
  // Nearby, it is first-order accurate: the error of a perturbation ε shrinks like ε².
  State dx;
  for (int i = 0; i < Model::kNx; ++i) dx[i] = 0.01 * std::cos(1.0 + i);
  Input du;
  for (int i = 0; i < Model::kNu; ++i) du[i] = 0.01 * std::sin(2.0 + i);
  auto err = [&](double e) {
    const State x = xr + e * dx;
    const Input u = ur + e * du;
    return (ltv.predict(x, u) - (x + ts * model.template dynamics<double>(x, u))).norm();
  };
  EXPECT_NEAR(err(1.0) / err(0.5), 4.0, 0.2);
}

TEST(Linearize, MatchesTheDefinitionMsttr) {
  const Msttr model;
  Msttr::State xr;
  xr << 12.0, -3.0, 4.0, 0.3, 0.7, 0.2, 0.3, -0.25;
  expect_definition(model, xr, Msttr::Input(0.4, -0.3, 0.2), 0.2);
}

TEST(Linearize, MatchesTheDefinitionSsttr) {
  const Ssttr model;
  Ssttr::State xr;
  xr << -5.0, 8.0, 3.0, -1.2, -0.3;
  expect_definition(model, xr, Ssttr::Input(0.4, 0.35), 0.2);
}

// The appendix's A_k and B_k (printed correctly) and C_k with the corrections of docs/paper-notes.md.
TEST(Linearize, MatchesThePaperAppendixMsttr) {
  const Msttr model;
  const double l1 = model.params().l1, l2 = model.params().l2, T = 0.2;
  const double v = 4.0, th = 0.7, psi = 0.2, d1 = 0.3, d2 = -0.25;
  Msttr::State xr;
  xr << 12.0, -3.0, v, 0.3, th, psi, d1, d2;
  const auto ltv = mcbf::linearize(model, xr, Msttr::Input(0.4, -0.3, 0.2), T);
  const double t1 = std::tan(d1), t2 = std::tan(d2), sec1 = 1 + t1 * t1, sec2 = 1 + t2 * t2;
  Msttr::StateMatrix A = Msttr::StateMatrix::Identity();
  A(0, 2) = std::cos(th) * T;
  A(0, 4) = -v * std::sin(th) * T;
  A(1, 2) = std::sin(th) * T;
  A(1, 4) = v * std::cos(th) * T;
  A(2, 3) = T;
  A(4, 2) = t1 / l1 * T;
  A(4, 6) = v / l1 * sec1 * T;
  A(5, 2) = (t1 / l1 - (t2 * std::cos(psi) + std::sin(psi)) / l2) * T;
  A(5, 5) = 1 - v / l2 * (-t2 * std::sin(psi) + std::cos(psi)) * T;
  A(5, 6) = v / l1 * sec1 * T;
  A(5, 7) = -v / l2 * sec2 * std::cos(psi) * T;
  Msttr::InputMatrix B = Msttr::InputMatrix::Zero();
  B(3, 0) = B(6, 1) = B(7, 2) = T;
  Msttr::State c = Msttr::State::Zero();
  c[0] = v * th * std::sin(th) * T;
  c[1] = -v * th * std::cos(th) * T;
  c[4] = -v / l1 * sec1 * d1 * T;
  c[5] =
      (v / l2 * (std::cos(psi) - t2 * std::sin(psi)) * psi - v / l1 * sec1 * d1 + v / l2 * std::cos(psi) * sec2 * d2) *
      T;
  EXPECT_LT((ltv.A - A).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((ltv.B - B).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((ltv.c - c).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Linearize, BadArgumentsGiveAStatus) {
  const Msttr model;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Msttr::State xr = Msttr::State::Zero();
  const Msttr::Input ur = Msttr::Input::Zero();
  mcbf::DiscreteLtv<Msttr> out;
  out.A.setConstant(7.0);
  EXPECT_EQ(mcbf::linearize(model, xr, ur, 0.0, out), LinearizeStatus::kInvalidSampleTime);
  EXPECT_EQ(mcbf::linearize(model, xr, ur, -0.2, out), LinearizeStatus::kInvalidSampleTime);
  EXPECT_EQ(mcbf::linearize(model, xr, ur, nan, out), LinearizeStatus::kInvalidSampleTime);
  EXPECT_EQ(mcbf::linearize(model, xr, Msttr::Input(0, nan, 0), 0.2, out), LinearizeStatus::kNonFiniteInput);
  xr[Msttr::kDelta2] = nan;
  EXPECT_EQ(mcbf::linearize(model, xr, ur, 0.2, out), LinearizeStatus::kNonFiniteState);
  xr[Msttr::kDelta2] = 0.0;
  xr[Msttr::kV] = 1e300;  // finite, but v tan δ / l overflows once squared terms appear
  xr[Msttr::kDelta1] = 1.5707963267948966;
  EXPECT_EQ(mcbf::linearize(model, xr, ur, 0.2, out), LinearizeStatus::kNonFiniteResult);
  EXPECT_EQ(out.A(0, 0), 7.0);  // untouched on failure
  xr.setZero();
  EXPECT_EQ(mcbf::linearize(model, xr, ur, 0.2, out), LinearizeStatus::kOk);
  EXPECT_EQ(out.A(0, 0), 1.0);
}

TEST(Linearize, AllocatesNothing) {
  const Msttr msttr;
  const Ssttr ssttr;
  Msttr::State xm;
  xm << 12.0, -3.0, 4.0, 0.3, 0.7, 0.2, 0.3, -0.25;
  Ssttr::State xs;
  xs << -5.0, 8.0, 3.0, -1.2, -0.3;
  mcbf::DiscreteLtv<Msttr> m;
  mcbf::DiscreteLtv<Ssttr> s;
  double sink = 0.0;
  mcbf::test::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) {
    m = mcbf::linearize(msttr, xm, Msttr::Input(0.1, 0.2, 0.3), 0.2);
    (void)mcbf::linearize(msttr, xm, Msttr::Input(0.1, 0.2, 0.3), 0.2, m);
    s = mcbf::linearize(ssttr, xs, Ssttr::Input(0.1, 0.2), 0.2);
    (void)mcbf::linearize(ssttr, xs, Ssttr::Input(0.1, 0.2), 0.2, s);
    sink += m.predict(xm, Msttr::Input::Zero()).sum() + s.predict(xs, Ssttr::Input::Zero()).sum();
  }
  const std::size_t n = counter.count();
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
