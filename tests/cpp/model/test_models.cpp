// The MSTTR and SSTTR models: analytic Jacobians against central finite differences, the affine
// form against the dynamics, the SSTTR as the MSTTR with δ2 = 0, the trailer's rolling constraint,
// and parameter validation naming the key.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

using mcbf::Body;
using mcbf::Msttr;
using mcbf::Ssttr;

// A state uniformly within the model's limits; unbounded positions in ±100 m, headings in ±π.
template <class Model>
typename Model::State random_state(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  typename Model::State x, m = model.state_max();
  for (int i = 0; i < Model::kNx; ++i) {
    double bound = std::isfinite(m[i]) ? m[i] : 100.0;
    if (i == Model::kTheta) bound = M_PI;
    x[i] = bound * unit(rng);
  }
  return x;
}

template <class Model>
typename Model::Input random_input(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  typename Model::Input u, m = model.input_max();
  for (int i = 0; i < Model::kNu; ++i) u[i] = m[i] * unit(rng);
  return u;
}

// Central differences of F, step scaled to each coordinate.
template <class Model>
void numeric_jacobians(const Model& model, const typename Model::State& x, const typename Model::Input& u,
                       typename Model::StateMatrix& dfdx, typename Model::InputMatrix& dfdu) {
  for (int j = 0; j < Model::kNx; ++j) {
    const double h = 1e-6 * (1.0 + std::abs(x[j]));
    typename Model::State xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    dfdx.col(j) = (model.template dynamics<double>(xp, u) - model.template dynamics<double>(xm, u)) / (2 * h);
  }
  for (int j = 0; j < Model::kNu; ++j) {
    const double h = 1e-6 * (1.0 + std::abs(u[j]));
    typename Model::Input up = u, um = u;
    up[j] += h;
    um[j] -= h;
    dfdu.col(j) = (model.template dynamics<double>(x, up) - model.template dynamics<double>(x, um)) / (2 * h);
  }
}

template <class Model>
void expect_jacobians_match_finite_differences(const Model& model) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const auto x = random_state(model, rng);
    const auto u = random_input(model, rng);
    typename Model::StateMatrix ax, nx;
    typename Model::InputMatrix au, nu;
    model.jacobians(x, u, ax, au);
    numeric_jacobians(model, x, u, nx, nu);
    // Relative 1e-6 with a floor of 1 so that exact zeros compare absolutely.
    for (int i = 0; i < Model::kNx; ++i) {
      for (int j = 0; j < Model::kNx; ++j)
        ASSERT_NEAR(ax(i, j), nx(i, j), 1e-6 * std::max(1.0, std::abs(nx(i, j)))) << "dF/dx(" << i << "," << j << ")";
      for (int j = 0; j < Model::kNu; ++j)
        ASSERT_NEAR(au(i, j), nu(i, j), 1e-6 * std::max(1.0, std::abs(nu(i, j)))) << "dF/du(" << i << "," << j << ")";
    }
  }
}

TEST(Msttr, JacobiansMatchFiniteDifferences) { expect_jacobians_match_finite_differences(Msttr{}); }
TEST(Ssttr, JacobiansMatchFiniteDifferences) { expect_jacobians_match_finite_differences(Ssttr{}); }

TEST(Msttr, AffineFormEqualsDynamics) {
  const Msttr model;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const auto x = random_state(model, rng);
    const auto u = random_input(model, rng);
    const Msttr::State affine = model.drift(x) + model.input_matrix(x) * model.affine_input(u);
    ASSERT_LT((affine - model.dynamics(x, u)).norm(), 1e-12);
    ASSERT_EQ(model.physical_input(model.affine_input(u)), u);
  }
}

// The set-points are what a vehicle taking a, δ1, δ2 (not their rates) is asked for: the states the
// integrator reaches when u is held over the period, checked against RK4 of the full model.
TEST(Msttr, SetpointIsTheStateTheHeldInputReaches) {
  const Msttr model;
  std::mt19937 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    const auto x = random_state(model, rng);
    const auto u = random_input(model, rng);
    const double period = 0.05 + 0.01 * (trial % 10);
    Msttr::State end = x;
    for (int k = 0; k < 10; ++k) end = mcbf::rk4_step(model, end, u, period / 10);
    const Msttr::Input sp = Msttr::setpoint(x, u, period);
    ASSERT_NEAR(sp[0], end[Msttr::kA], 1e-12);
    ASSERT_NEAR(sp[1], end[Msttr::kDelta1], 1e-12);
    ASSERT_NEAR(sp[2], end[Msttr::kDelta2], 1e-12);
  }
  EXPECT_STREQ(Msttr::setpoint_name(2), "delta2");
  const Ssttr::Input u(0.5, -0.1);
  EXPECT_EQ(Ssttr::setpoint(Ssttr::State::Zero(), u, 0.1), u);  // its inputs are the set-points
}

TEST(Ssttr, AffineFormEqualsDynamics) {
  const Ssttr model;
  std::mt19937 rng(13);
  for (int trial = 0; trial < 1000; ++trial) {
    const auto x = random_state(model, rng);
    const auto u = random_input(model, rng);
    const Ssttr::Input w = model.affine_input(u);
    EXPECT_DOUBLE_EQ(w[Ssttr::kTanDelta1], std::tan(u[Ssttr::kDelta1]));
    const Ssttr::State affine = model.drift(x) + model.input_matrix(x) * w;
    ASSERT_LT((affine - model.dynamics(x, u)).norm(), 1e-12);
    ASSERT_LT((model.physical_input(w) - u).norm(), 1e-15);
  }
  EXPECT_DOUBLE_EQ(model.affine_input_max()[Ssttr::kTanDelta1], std::tan(model.input_max()[Ssttr::kDelta1]));
}

// The paper: "an SSTTR model can be obtained by substituting δ2 = 0". With a held acceleration a
// and steering δ1 as states of the MSTTR, the shared coordinates must evolve identically.
TEST(Ssttr, IsTheMsttrWithoutTrailerSteering) {
  const Msttr msttr;
  const Ssttr ssttr;
  std::mt19937 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    const auto xs = random_state(ssttr, rng);
    const auto us = random_input(ssttr, rng);
    Msttr::State xm;
    xm << xs[Ssttr::kX1], xs[Ssttr::kY1], xs[Ssttr::kV], us[Ssttr::kAccel], xs[Ssttr::kTheta], xs[Ssttr::kPsi],
        us[Ssttr::kDelta1], 0.0;
    const Msttr::State fm = msttr.dynamics(xm, Msttr::Input(Msttr::Input::Zero()));
    const Ssttr::State fs = ssttr.dynamics(xs, us);
    EXPECT_NEAR(fs[Ssttr::kX1], fm[Msttr::kX1], 1e-12);
    EXPECT_NEAR(fs[Ssttr::kY1], fm[Msttr::kY1], 1e-12);
    EXPECT_NEAR(fs[Ssttr::kV], fm[Msttr::kV], 1e-12);
    EXPECT_NEAR(fs[Ssttr::kTheta], fm[Msttr::kTheta], 1e-12);
    EXPECT_NEAR(fs[Ssttr::kPsi], fm[Msttr::kPsi], 1e-12);
    for (Body body : {Body::kTractor, Body::kTrailer}) {
      const auto ps = ssttr.pose(xs, body);
      const auto pm = msttr.pose(xm, body);
      EXPECT_NEAR(ps.x, pm.x, 1e-12);
      EXPECT_NEAR(ps.y, pm.y, 1e-12);
      EXPECT_NEAR(ps.heading, pm.heading, 1e-12);
    }
  }
}

// Rolling without slip: the trailer axle's velocity (the time derivative of its pose, by finite
// differences along the flow) makes the angle −δ2 with the trailer's axis, and the tractor's
// moves along its heading. A check of pose() against dynamics() that shares no formula with them.
TEST(Msttr, BodiesRollWithoutSlip) {
  const Msttr model;
  std::mt19937 rng(19);
  for (int trial = 0; trial < 200; ++trial) {
    auto x = random_state(model, rng);
    x[Msttr::kV] = std::abs(x[Msttr::kV]) + 0.5;
    const auto u = random_input(model, rng);
    const double h = 1e-6;
    const Msttr::State f = model.dynamics(x, u);
    for (Body body : {Body::kTractor, Body::kTrailer}) {
      const auto p_plus = model.pose<double>(x + h * f, body);
      const auto p_minus = model.pose<double>(x - h * f, body);
      const double vx = (p_plus.x - p_minus.x) / (2 * h), vy = (p_plus.y - p_minus.y) / (2 * h);
      const auto q = model.pose(x, body);
      const double along = vx * std::cos(q.heading) + vy * std::sin(q.heading);
      const double across = -vx * std::sin(q.heading) + vy * std::cos(q.heading);
      const double slip = body == Body::kTractor ? 0.0 : -std::tan(x[Msttr::kDelta2]) * along;
      EXPECT_NEAR(across, slip, 1e-6 * (1 + std::abs(along))) << mcbf::body_name(body);
    }
  }
}

TEST(Msttr, BodyPointIsOffsetAlongTheHeading) {
  const Msttr model;
  Msttr::State x;
  x << 1.0, 2.0, 3.0, 0.0, 0.3, 0.2, 0.1, 0.0;
  const auto q = model.pose(x, Body::kTrailer);
  EXPECT_NEAR(q.x, 1.0 - 5.5 * std::cos(0.1), 1e-15);  // eq. (24), θ − ψ = 0.1
  EXPECT_NEAR(q.y, 2.0 - 5.5 * std::sin(0.1), 1e-15);
  const auto p = model.body_point(x, Body::kTrailer, 2.0);
  EXPECT_NEAR(std::hypot(p.x - q.x, p.y - q.y), 2.0, 1e-12);
  EXPECT_NEAR(std::atan2(p.y - q.y, p.x - q.x), 0.1, 1e-12);
}

template <class Fn>
std::string message_of(Fn fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Msttr, InvalidParametersNameTheKey) {
  mcbf::MsttrParams p;
  p.l1 = 0.0;
  EXPECT_NE(message_of([&] { Msttr{p}; }).find("msttr.l1"), std::string::npos);
  p = {};
  p.limits.omega2_max = -1.0;
  EXPECT_NE(message_of([&] { Msttr{p}; }).find("msttr.limits.omega2_max"), std::string::npos);
  p = {};
  p.trailer.width = 0.0;
  EXPECT_NE(message_of([&] { Msttr{p}; }).find("msttr.trailer.width"), std::string::npos);
  p = {};
  p.l2 = std::nan("");
  EXPECT_NE(message_of([&] { Msttr{p}; }).find("msttr.l2"), std::string::npos);
}

TEST(Ssttr, InvalidParametersNameTheKey) {
  mcbf::SsttrParams p;
  p.l2 = -2.0;
  EXPECT_NE(message_of([&] { Ssttr{p}; }).find("ssttr.l2"), std::string::npos);
  p = {};
  p.limits.delta1_max = 2.0;  // beyond π/2: tan δ1 would not be monotonic
  EXPECT_NE(message_of([&] { Ssttr{p}; }).find("ssttr.limits"), std::string::npos);
  p = {};
  p.tractor.width = 0.0;
  EXPECT_NE(message_of([&] { Ssttr{p}; }).find("ssttr.tractor.width"), std::string::npos);
}

}  // namespace
