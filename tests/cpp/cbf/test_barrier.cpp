// Barrier derivatives from the Taylor/dual AD against independent computations: the hand-derived
// decoupling rows of docs/paper-notes.md, finite differences of h along RK4 trajectories, and the
// relative degrees the AD finds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mcbf/cbf/barrier.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace {

using mcbf::Body;
using mcbf::Msttr;
using mcbf::Obstacle;
using mcbf::Ssttr;

template <class Model, int R>
typename mcbf::FlowSeries<Model, R>::Series point_series(const Model& m, const typename Model::State& x, Body body,
                                                         double offset, const Obstacle& o, double clearance) {
  typename mcbf::FlowSeries<Model, R>::State xs;
  mcbf::propagate_flow<R>(m, x, xs);
  return mcbf::obstacle_barrier(m.template body_point<typename mcbf::FlowSeries<Model, R>::Series>(xs, body, offset), o,
                                clearance);
}

Msttr::State random_msttr_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Msttr::State x;
  x << 10 * u(rng), 10 * u(rng), 2 + 6 * (u(rng) + 1), 0.9 * u(rng), 3 * u(rng), 0.7 * u(rng), 0.7 * u(rng),
      0.7 * u(rng);
  return x;
}

TEST(Barrier, MsttrRowsMatchTheHandDerivationInNotes) {
  const Msttr m;
  const double l1 = m.params().l1;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Msttr::State x = random_msttr_state(rng);
    const Obstacle o{20 * u(rng), 20 * u(rng), 1.0, 0.0, 0.0};
    const double dx = x[Msttr::kX1] - o.x, dy = x[Msttr::kY1] - o.y;
    const double th = x[Msttr::kTheta], psi = x[Msttr::kPsi], v = x[Msttr::kV];
    const double d1 = x[Msttr::kDelta1], d2 = x[Msttr::kDelta2];
    // Tractor, relative degree 3: [2(dx cθ + dy sθ), −2v²(dx sθ − dy cθ)/(l1 cos²δ1), 0].
    const auto h1 = mcbf::barrier_derivatives<3>(point_series<Msttr, 3>(m, x, Body::kTractor, 0.0, o, 3.6), 3);
    EXPECT_EQ(h1.leak, 0.0);
    const double scale1 = 1 + std::fabs(dx) + std::fabs(dy);
    EXPECT_NEAR(h1.lg_lf[0], 2 * (dx * std::cos(th) + dy * std::sin(th)), 1e-12 * scale1);
    EXPECT_NEAR(h1.lg_lf[1], -2 * v * v * (dx * std::sin(th) - dy * std::cos(th)) / (l1 * std::cos(d1) * std::cos(d1)),
                1e-12 * scale1 * v * v);
    EXPECT_EQ(h1.lg_lf[2], 0.0);
    EXPECT_NEAR(h1.h[0], dx * dx + dy * dy - 4.6 * 4.6, 1e-12 * scale1 * scale1);
    EXPECT_NEAR(h1.h[1], 2 * v * (dx * std::cos(th) + dy * std::sin(th)), 1e-12 * scale1 * v);
    // Trailer, relative degree 2: [0, 0, 2 v cosψ sec²δ2 (dx s(θ−ψ) − dy c(θ−ψ))], dx from the tractor point.
    const auto h2 = mcbf::barrier_derivatives<3>(point_series<Msttr, 3>(m, x, Body::kTrailer, 0.0, o, 2.0), 2);
    EXPECT_EQ(h2.leak, 0.0);
    EXPECT_EQ(h2.lg_lf[0], 0.0);
    EXPECT_EQ(h2.lg_lf[1], 0.0);
    const double c2 = std::cos(d2);
    EXPECT_NEAR(h2.lg_lf[2], 2 * v * std::cos(psi) / (c2 * c2) * (dx * std::sin(th - psi) - dy * std::cos(th - psi)),
                1e-12 * scale1 * v / (c2 * c2));
  }
}

// h^(j) at t = 0 from central differences of h(x(t)) along an RK4 trajectory with w held:
// j < r must not depend on w; j = r is L_f^r h + L_g L_f^(r−1) h · w.
template <class Model>
void check_against_trajectory(const Model& m, const typename Model::State& x0, const typename Model::Input& w,
                              Body body, double offset, int r, double tol) {
  using State = typename Model::State;
  const Obstacle o{x0[0] + 7.0, x0[1] - 3.0, 1.0, 0.4, -0.3};
  auto flow = [&](const State& x) -> State {
    return m.template drift<double>(x) + m.template input_matrix<double>(x) * w;
  };
  auto h_at = [&](double t) {
    State x = x0;
    const int n = 40;
    const double dt = t / n;
    for (int i = 0; i < n; ++i) {
      const State k1 = flow(x), k2 = flow(x + 0.5 * dt * k1), k3 = flow(x + 0.5 * dt * k2), k4 = flow(x + dt * k3);
      x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const auto p = m.template body_point<double>(x, body, offset);
    const Obstacle ot = o.advanced(t);
    const double d = 2.0 + o.radius;
    return (p.x - ot.x) * (p.x - ot.x) + (p.y - ot.y) * (p.y - ot.y) - d * d;
  };
  const double e = 0.004;
  double f[9];
  for (int i = -4; i <= 4; ++i) f[i + 4] = h_at(i * e);
  // Fourth-order accurate central stencils for the first three derivatives.
  const double d1 = (f[2] - 8 * f[3] + 8 * f[5] - f[6]) / (12 * e);
  const double d2 = (-f[2] + 16 * f[3] - 30 * f[4] + 16 * f[5] - f[6]) / (12 * e * e);
  const double d3 = (f[1] - 8 * f[2] + 13 * f[3] - 13 * f[5] + 8 * f[6] - f[7]) / (8 * e * e * e);
  const double fd[4] = {f[4], d1, d2, d3};
  const auto hs = point_series<Model, 3>(m, x0, body, offset, o, 2.0);
  const auto d = mcbf::barrier_derivatives<3>(hs, r);
  for (int j = 0; j <= r; ++j) {
    const double predicted = j < r ? d.h[j] : d.highest(w);
    EXPECT_NEAR(predicted, fd[j], tol * (1 + std::fabs(fd[j]))) << "order " << j;
  }
}

TEST(Barrier, DerivativesAgreeWithFiniteDifferencesAlongTrajectories) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  const Msttr m;
  const Ssttr s;
  for (int trial = 0; trial < 10; ++trial) {
    const Msttr::State x = random_msttr_state(rng);
    const Msttr::Input w(2 * u(rng), 1.2 * u(rng), 0.4 * u(rng));
    check_against_trajectory(m, x, w, Body::kTractor, 0.0, 3, 1e-5);
    check_against_trajectory(m, x, w, Body::kTrailer, 0.0, 2, 1e-5);
    Ssttr::State xs;
    xs << 10 * u(rng), 10 * u(rng), 2 + 5 * (u(rng) + 1), 3 * u(rng), 0.7 * u(rng);
    const Ssttr::Input ws(u(rng), 0.9 * u(rng));
    check_against_trajectory(s, xs, ws, Body::kTractor, 0.0, 2, 1e-5);
    check_against_trajectory(s, xs, ws, Body::kTrailer, 0.0, 2, 1e-5);
    check_against_trajectory(s, xs, ws, Body::kTractor, 1.5, 1, 1e-5);
  }
}

TEST(Barrier, RelativeDegreesFoundByTheAd) {
  const Msttr m;
  const Ssttr s;
  const Msttr::State x = (Msttr::State() << 1, 2, 4, 0.3, 0.5, 0.2, 0.1, -0.2).finished();
  const Ssttr::State xs = (Ssttr::State() << 1, 2, 4, 0.5, 0.2).finished();
  const Obstacle o{9, -4, 1, 0, 0};
  EXPECT_EQ(mcbf::input_order(point_series<Msttr, 4>(m, x, Body::kTractor, 0.0, o, 3.6)), 3);
  EXPECT_EQ(mcbf::input_order(point_series<Msttr, 4>(m, x, Body::kTrailer, 0.0, o, 2.0)), 2);
  EXPECT_EQ(mcbf::input_order(point_series<Msttr, 4>(m, x, Body::kTractor, 2.0, o, 1.0)), 2);  // θ̈ holds ω1
  EXPECT_EQ(mcbf::input_order(point_series<Ssttr, 4>(s, xs, Body::kTractor, 0.0, o, 3.6)), 2);
  EXPECT_EQ(mcbf::input_order(point_series<Ssttr, 4>(s, xs, Body::kTrailer, 0.0, o, 2.0)), 2);
  EXPECT_EQ(mcbf::input_order(point_series<Ssttr, 4>(s, xs, Body::kTractor, 2.0, o, 1.0)), 1);  // θ̇ holds tanδ1
  typename mcbf::FlowSeries<Msttr, 4>::State flow;
  mcbf::propagate_flow<4>(m, x, flow);
  EXPECT_EQ(mcbf::input_order(mcbf::state_limit_barrier(flow[Msttr::kDelta1], 0.784, true)), 1);
  EXPECT_EQ(mcbf::input_order(mcbf::state_limit_barrier(flow[Msttr::kDelta2], 0.784, false)), 1);
  EXPECT_EQ(mcbf::input_order(mcbf::state_limit_barrier(flow[Msttr::kPsi], 0.784, true)), 2);
  EXPECT_EQ(mcbf::input_order(mcbf::state_limit_barrier(flow[Msttr::kV], 20.0, true)), 2);
  typename mcbf::FlowSeries<Ssttr, 4>::State sflow;
  mcbf::propagate_flow<4>(s, xs, sflow);
  EXPECT_EQ(mcbf::input_order(mcbf::state_limit_barrier(sflow[Ssttr::kPsi], 0.784, true)), 1);
  // At v = 0 the trailer's row vanishes (docs/paper-notes.md): the input appears only later.
  Msttr::State x0 = x;
  x0[Msttr::kV] = 0.0;
  const auto d = mcbf::barrier_derivatives<4>(point_series<Msttr, 4>(m, x0, Body::kTrailer, 0.0, o, 2.0), 2);
  EXPECT_EQ(d.lg_lf.norm(), 0.0);
}

// The per-point factorisation used by the filter equals the direct obstacle barrier, also far
// from the origin (where |p|² − 2 p·o + |o|² would cancel catastrophically).
TEST(Barrier, PointSeriesEqualsDirectBarrier) {
  const Msttr m;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  using FS = mcbf::FlowSeries<Msttr, 3>;
  for (int trial = 0; trial < 100; ++trial) {
    Msttr::State x = random_msttr_state(rng);
    x[Msttr::kX1] += 4e5 * (trial % 2);  // UTM-like coordinates for half of the cases
    FS::State xs;
    mcbf::propagate_flow<3>(m, x, xs);
    for (Body body : {Body::kTractor, Body::kTrailer}) {
      const auto p = m.body_point<FS::Series>(xs, body, 0.7 * u(rng));
      const mcbf::PointSeries<FS::Series> ps(p);
      const Obstacle o{x[0] + 20 * u(rng), x[1] + 20 * u(rng), 1.0 + u(rng) * 0.5, u(rng), u(rng)};
      const auto a = mcbf::obstacle_barrier(p, o, 2.0);
      const auto b = ps.obstacle_barrier(o, 2.0);
      for (int j = 0; j <= 3; ++j) {
        const double scale = 1 + std::fabs(a.c[j].v);
        EXPECT_NEAR(a.c[j].v, b.c[j].v, 1e-12 * scale * (trial % 2 ? 1e6 : 1)) << j;
        for (int l = 0; l < 3; ++l)
          EXPECT_NEAR(a.c[j].d[l], b.c[j].d[l], 1e-12 * (1 + std::fabs(a.c[j].d[l])) * (trial % 2 ? 1e6 : 1));
      }
    }
  }
}

// A barrier written once as a generic lambda (an ellipse around a point, time-varying), without
// any derivation, against finite differences of the same expression along the flow.
TEST(Barrier, GenericBarrierNeedsNoDerivation) {
  const Msttr m;
  const Msttr::State x = (Msttr::State() << 0.5, -1, 5, 0.2, 0.3, 0.1, 0.2, -0.1).finished();
  auto h = [&](const auto& xs, const auto& t) {
    const auto p = m.body_point<typename std::decay_t<decltype(t)>>(xs, Body::kTrailer, 1.0);
    const auto ex = (p.x - (8.0 + 0.5 * t)) / 3.0;
    const auto ey = (p.y - 2.0) / 1.5;
    return ex * ex + ey * ey - 1.0;
  };
  const auto hs = mcbf::barrier_series<3>(m, x, h);
  const int r = mcbf::input_order(hs);
  EXPECT_EQ(r, 2);
  auto value = [&](double t) {
    const Msttr::Input w = Msttr::Input::Zero();
    Msttr::State y = x;
    const int n = 400;
    const double dt = t / n;
    for (int i = 0; i < n; ++i) {
      auto F = [&](const Msttr::State& z) { return m.dynamics<double>(z, w); };
      const Msttr::State k1 = F(y), k2 = F(y + 0.5 * dt * k1), k3 = F(y + 0.5 * dt * k2), k4 = F(y + dt * k3);
      y += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const auto p = m.body_point<double>(y, Body::kTrailer, 1.0);
    const double ex = (p.x - (8.0 + 0.5 * t)) / 3.0, ey = (p.y - 2.0) / 1.5;
    return ex * ex + ey * ey - 1.0;
  };
  const double e = 0.02;
  const double d1 = (value(-2 * e) - 8 * value(-e) + 8 * value(e) - value(2 * e)) / (12 * e);
  const double d2 = (-value(-2 * e) + 16 * value(-e) - 30 * value(0) + 16 * value(e) - value(2 * e)) / (12 * e * e);
  EXPECT_NEAR(hs.c[0].v, value(0), 1e-12);
  EXPECT_NEAR(hs.derivative(1).v, d1, 1e-6 * (1 + std::fabs(d1)));
  EXPECT_NEAR(hs.derivative(2).v, d2, 1e-5 * (1 + std::fabs(d2)));
}

}  // namespace
