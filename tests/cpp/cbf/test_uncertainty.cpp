// Declared uncertainty: the margins of cbf/uncertainty.hpp against sampled worst cases (the true
// point moved by state errors and wheelbases within the bounds; the point's speed and its travel
// within a delay under admissible inputs), and the filter's clearances with and without them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/cbf/uncertainty.hpp"
#include "mcbf/model/integrate.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "paper_vehicle.hpp"

namespace {

using mcbf::Body;
using mcbf::DeclaredUncertainty;
using mcbf::Msttr;
using mcbf::Ssttr;

DeclaredUncertainty example() {
  DeclaredUncertainty u;
  u.l1_low = 2.3;
  u.l1_high = 2.8;
  u.l2_low = 5.0;
  u.l2_high = 6.1;
  u.position = 0.4;
  u.heading = 0.05;
  u.articulation = 0.07;
  u.speed = 0.3;
  u.delay = 0.15;
  return u;
}

template <class Model>
typename Model::State random_state(const Model& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  typename Model::State x = Model::State::Zero();
  const auto smax = m.state_max();
  for (int i = 0; i < Model::kNx; ++i) x[i] = std::isfinite(smax[i]) ? 0.95 * smax[i] * unit(rng) : 30.0 * unit(rng);
  x[Model::kV] = 6.0 * unit(rng);
  return x;
}

template <class Model>
Model with_wheelbases(const Model& m, double l1, double l2) {
  auto p = m.params();
  p.l1 = l1;
  p.l2 = l2;
  return Model(p);
}

// The model's point at the estimate vs the true vehicle's point at the truth, over every error and
// wheelbase within the bounds (extremes included, where the worst case lies).
template <class Model>
void check_static_margin(const Model& model) {
  const DeclaredUncertainty u = example();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::bernoulli_distribution extreme(0.5);
  for (const Body body : {Body::kTractor, Body::kTrailer})
    for (const double offset : {0.0, 1.5, -2.0, 7.0}) {
      const double margin = mcbf::static_point_margin(model.params().l2, body, offset, u);
      double worst = 0.0;
      for (int n = 0; n < 20000; ++n) {
        const auto x = random_state(model, rng);
        auto truth = x;
        const double angle = M_PI * unit(rng);
        const double r = extreme(rng) ? u.position : u.position * std::abs(unit(rng));
        truth[Model::kX1] += r * std::cos(angle);
        truth[Model::kY1] += r * std::sin(angle);
        truth[Model::kTheta] += extreme(rng) ? u.heading * (unit(rng) > 0 ? 1 : -1) : u.heading * unit(rng);
        truth[Model::kPsi] += extreme(rng) ? u.articulation * (unit(rng) > 0 ? 1 : -1) : u.articulation * unit(rng);
        const double l2 = extreme(rng) ? (unit(rng) > 0 ? u.l2_high : u.l2_low)
                                       : 0.5 * (u.l2_low + u.l2_high) + 0.5 * (u.l2_high - u.l2_low) * unit(rng);
        const Model true_model = with_wheelbases(model, model.params().l1, l2);
        const auto p = model.template body_point<double>(x, body, offset);
        const auto q = true_model.template body_point<double>(truth, body, offset);
        worst = std::max(worst, std::hypot(p.x - q.x, p.y - q.y));
      }
      EXPECT_LE(worst, margin + 1e-12) << mcbf::body_name(body) << " offset " << offset;
      // The bound is not vacuous: sampled cases come close to it.
      EXPECT_GE(worst, 0.9 * margin) << mcbf::body_name(body) << " offset " << offset;
    }
}

TEST(Uncertainty, StaticMarginBoundsSampledWorstCasesMsttr) { check_static_margin(Msttr{}); }
TEST(Uncertainty, StaticMarginBoundsSampledWorstCasesSsttr) { check_static_margin(Ssttr{}); }

TEST(Uncertainty, NothingDeclaredIsNoMargin) {
  const DeclaredUncertainty none;
  EXPECT_FALSE(none.any());
  for (const Body body : {Body::kTractor, Body::kTrailer})
    EXPECT_EQ(mcbf::static_point_margin(5.5, body, 1.0, none), 0.0);
}

// |dp/dt| <= factor · |v| for every state within the limits, every admissible input and every
// wheelbase in the intervals (the truth's dynamics).
template <class Model>
void check_speed_factor(const Model& model) {
  const DeclaredUncertainty u = example();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const Body body : {Body::kTractor, Body::kTrailer})
    for (const double offset : {0.0, 2.0, -1.0}) {
      const double factor = mcbf::point_speed_factor(model, body, offset, u);
      double worst = 0.0;
      for (int n = 0; n < 5000; ++n) {
        const auto x = random_state(model, rng);
        typename Model::Input w;
        const auto wmax = model.input_max();
        for (int i = 0; i < Model::kNu; ++i) w[i] = wmax[i] * unit(rng);
        const double l1 = unit(rng) > 0 ? u.l1_low : u.l1_high, l2 = unit(rng) > 0 ? u.l2_low : u.l2_high;
        const Model truth = with_wheelbases(model, l1, l2);
        const double h = 1e-6;
        const auto dx = truth.template dynamics<double>(x, w);
        const auto a = truth.template body_point<double>(typename Model::State(x - h * dx), body, offset);
        const auto b = truth.template body_point<double>(typename Model::State(x + h * dx), body, offset);
        const double speed = std::hypot(b.x - a.x, b.y - a.y) / (2 * h);
        if (std::abs(x[Model::kV]) > 0.1) worst = std::max(worst, speed / std::abs(x[Model::kV]));
      }
      EXPECT_LE(worst, factor * (1 + 1e-6)) << mcbf::body_name(body) << " offset " << offset;
    }
}

TEST(Uncertainty, PointSpeedFactorBoundsTheTruthMsttr) { check_speed_factor(Msttr{}); }
TEST(Uncertainty, PointSpeedFactorBoundsTheTruthSsttr) { check_speed_factor(Ssttr{}); }

// Within the delay, under any admissible input held piecewise, the true point travels at most
// delay · speed bound · factor from where the measurement put it.
TEST(Uncertainty, DelayTravelBoundsSampledTrajectories) {
  const Msttr model;
  DeclaredUncertainty u = example();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    auto x = random_state(model, rng);
    x[Msttr::kA] = model.params().limits.a_max * unit(rng);
    const auto measured_v = x[Msttr::kV] + u.speed * unit(rng);
    const Msttr truth =
        with_wheelbases(model, unit(rng) > 0 ? u.l1_low : u.l1_high, unit(rng) > 0 ? u.l2_low : u.l2_high);
    for (const Body body : {Body::kTractor, Body::kTrailer}) {
      const auto p0 = truth.body_point<double>(x, body, 0.0);
      auto y = x;
      const int steps = 15;
      for (int k = 0; k < steps; ++k) {
        Msttr::Input w;
        for (int i = 0; i < 3; ++i) w[i] = model.input_max()[i] * unit(rng);
        // |a| <= a_max, as the filter's a-limit barrier holds it.
        if (std::abs(y[Msttr::kA] + w[0] * u.delay / steps) > model.params().limits.a_max) w[0] = 0.0;
        y = mcbf::rk4_step(truth, y, w, u.delay / steps);
      }
      const auto p1 = truth.body_point<double>(y, body, 0.0);
      const double bound =
          u.delay * mcbf::delay_speed_bound(model, measured_v, u) * mcbf::point_speed_factor(model, body, 0.0, u);
      EXPECT_LE(std::hypot(p1.x - p0.x, p1.y - p0.y), bound * (1 + 1e-9) + 1e-12);
    }
  }
}

// The filter's barrier with declared uncertainty is |p − o|² − (ρ + margins)², computed here
// independently; with none declared it is the nominal barrier, bit for bit.
TEST(Uncertainty, FilterClearancesCarryTheMargins) {
  // The paper's points (no speed term: the barrier is the plain distance) on boxes they cover.
  const Msttr model = mcbf::test::paper_msttr();
  mcbf::SafetyFilterConfig nominal = mcbf::paper_config(model);
  mcbf::SafetyFilterConfig robust = nominal;
  robust.uncertainty = example();
  robust.uncertainty.obstacle_position = 0.2;
  robust.uncertainty.obstacle_radius = 0.1;
  mcbf::SafetyFilter<Msttr, 4> plain(model, nominal), inflated(model, robust), zero(model, [&] {
    auto c = nominal;
    c.uncertainty = DeclaredUncertainty{};
    return c;
  }());
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = 3.0;
  x[Msttr::kPsi] = 0.1;
  const mcbf::Obstacle obstacles[1] = {{20.0, 3.0, 1.0, 0.5, -0.2}};
  const mcbf::ObstacleView view{obstacles, 1};
  mcbf::SafetyFilter<Msttr, 4>::Result a, b, c;
  plain.evaluate(x, view, a);
  inflated.evaluate(x, view, b);
  zero.evaluate(x, view, c);
  const DeclaredUncertainty& u = robust.uncertainty;
  for (int p = 0; p < 2; ++p) {
    const auto& spec = nominal.points[p];
    const auto q = model.body_point<double>(x, spec.body, spec.offset);
    const double d2 = std::pow(q.x - 20.0, 2) + std::pow(q.y - 3.0, 2);
    const double speed = std::min(model.params().limits.v_max, 3.0 + u.speed + model.params().limits.a_max * u.delay);
    const double rho =
        spec.clearance + mcbf::static_point_margin(model.params().l2, spec.body, spec.offset, u) + 0.2 + 0.1 +
        u.delay * (speed * mcbf::point_speed_factor(model, spec.body, spec.offset, u) + std::hypot(0.5, -0.2));
    EXPECT_NEAR(b.barriers[p].h, d2 - std::pow(rho + 1.0, 2), 1e-9);
    EXPECT_NEAR(a.barriers[p].h, d2 - std::pow(spec.clearance + 1.0, 2), 1e-9);
    EXPECT_EQ(a.barriers[p].h, c.barriers[p].h);
    EXPECT_LT(b.barriers[p].h, a.barriers[p].h);
  }
}

TEST(Uncertainty, FilterRefusesABadDeclaration) {
  mcbf::SafetyFilterConfig c = mcbf::default_config(Msttr{});
  c.uncertainty.heading = -0.1;
  try {
    mcbf::SafetyFilter<Msttr, 4> f(Msttr{}, c);
    FAIL() << "a negative bound was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("uncertainty.heading"), std::string::npos) << e.what();
  }
}

}  // namespace
