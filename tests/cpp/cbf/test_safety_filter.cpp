// The safety filter: configuration checks (the points must cover every protected body's box),
// statuses for every bad input, the rows it solves, the relaxed path, capacity handling and zero heap
// allocations in filter(). The paper's configurations on models its discs cover (paper_vehicle.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "mcbf/cbf/safety_filter.hpp"
#include "mcbf/model/geometry.hpp"
#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"
#include "paper_vehicle.hpp"

namespace {

using mcbf::Body;
using mcbf::Gains;
using mcbf::Msttr;
using mcbf::Obstacle;
using mcbf::ObstacleView;
using mcbf::SafetyStatus;
using mcbf::Ssttr;
using mcbf::test::paper_msttr;
using mcbf::test::paper_ssttr;
using MsttrFilter = mcbf::SafetyFilter<Msttr, 8>;
using SsttrFilter = mcbf::SafetyFilter<Ssttr, 8>;

Msttr::State cruising(double v = 4.0) {
  Msttr::State x = Msttr::State::Zero();
  x[Msttr::kV] = v;
  return x;
}

TEST(SafetyFilter, DegreesOfTheDefaultConfigurations) {
  const MsttrFilter f(paper_msttr(), mcbf::paper_config(paper_msttr()));
  EXPECT_EQ(f.point_degree(0), 3);        // tractor
  EXPECT_EQ(f.point_degree(1), 2);        // trailer
  EXPECT_EQ(f.state_limit_degree(0), 1);  // δ1
  EXPECT_EQ(f.state_limit_degree(1), 1);  // δ2
  EXPECT_EQ(f.state_limit_degree(2), 2);  // ψ
  EXPECT_TRUE(f.gains_theorem_backed());
  const SsttrFilter s(paper_ssttr(), mcbf::paper_config(paper_ssttr()));
  EXPECT_EQ(s.point_degree(0), 2);
  EXPECT_EQ(s.point_degree(1), 2);
  EXPECT_EQ(s.state_limit_degree(0), 1);
  const SsttrFilter e(paper_ssttr(), mcbf::ecbf_config(paper_ssttr()));
  EXPECT_EQ(e.point_degree(0), 2);
  EXPECT_TRUE(e.gains_theorem_backed());  // [1, 2] as coefficients = (s + 1)²
}

TEST(SafetyFilter, ConfigurationErrorsNameTheKey) {
  auto message = [](const mcbf::SafetyFilterConfig& c) -> std::string {
    try {
      MsttrFilter f(paper_msttr(), c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  mcbf::SafetyFilterConfig c = mcbf::paper_config(paper_msttr());
  c.points[0].declared_degree = 2;
  EXPECT_NE(message(c).find("points[0] (tractor[0]).declared_degree = 2"), std::string::npos) << message(c);
  c = mcbf::paper_config(paper_msttr());
  c.points[1].gains = Gains::nested({1, 2, 2});
  EXPECT_NE(message(c).find("points[1] (trailer[0]).gains"), std::string::npos) << message(c);
  c = mcbf::paper_config(paper_msttr());
  c.points[0].clearance = -1;
  EXPECT_NE(message(c).find("points[0].clearance = -1"), std::string::npos) << message(c);
  c = mcbf::paper_config(paper_msttr());
  c.weights = {1, 2};
  EXPECT_NE(message(c).find("weights"), std::string::npos);
  c = mcbf::paper_config(paper_msttr());
  c.state_limits[0].index = 11;
  EXPECT_NE(message(c).find("state_limits[0].index = 11"), std::string::npos) << message(c);
  c = mcbf::paper_config(paper_msttr());
  c.slack_penalty = 0;
  EXPECT_NE(message(c).find("slack_penalty"), std::string::npos);
  c = mcbf::paper_config(paper_msttr());
  c.state_limits.push_back({Msttr::kX1, std::numeric_limits<double>::quiet_NaN(), Gains::nested({1.0}), 0});
  EXPECT_NE(message(c).find("state_limits[5].limit (x1)"), std::string::npos) << message(c);  // state_max = inf
  EXPECT_THROW(Gains::nested({1.0, -2.0}), std::invalid_argument);
  EXPECT_THROW(Gains::coefficients({}), std::invalid_argument);
}

// Points that leave part of a protected body's box outside their discs are refused, naming the body,
// the box and the point no disc holds; the default configuration covers the model's own boxes.
TEST(SafetyFilter, PointsMustCoverEveryProtectedBox) {
  auto message = [](const Msttr& model, const mcbf::SafetyFilterConfig& c) -> std::string {
    try {
      MsttrFilter f(model, c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  // The paper's discs on the default boxes: the tractor's front corners are 3.64 m from its axle.
  const std::string paper = message(Msttr{}, mcbf::paper_config(Msttr{}));
  EXPECT_NE(paper.find("safety_filter.points: the tractor's box (3.5 m ahead, 1 m behind, 2 m wide) is not covered: "
                       "the front-left corner (3.500, 1.000) lies outside every tractor point's disc"),
            std::string::npos)
      << paper;
  EXPECT_EQ(message(paper_msttr(), mcbf::paper_config(paper_msttr())), "");
  // A body without a point, and a point that leaves the middle of the edges out.
  mcbf::SafetyFilterConfig c = mcbf::paper_config(paper_msttr());
  c.points.pop_back();
  EXPECT_NE(message(paper_msttr(), c).find("the trailer has no barrier point"), std::string::npos);
  c.protected_bodies[static_cast<int>(Body::kTrailer)] = false;  // said so: accepted
  EXPECT_EQ(message(paper_msttr(), c), "");
  c = mcbf::paper_config(paper_msttr());
  c.points[0] = {Body::kTractor, -0.5, 1.6, Gains::nested({1.0, 2.0}), 0};
  c.points.push_back({Body::kTractor, 3.0, 1.6, Gains::nested({1.0, 2.0}), 0});
  EXPECT_NE(message(paper_msttr(), c).find("its left and right edges 1.250 m ahead of the reference point"),
            std::string::npos)
      << message(paper_msttr(), c);
  // A declared footprint uncertainty grows the box the points must cover.
  c = mcbf::paper_config(paper_msttr());
  c.uncertainty.footprint = 0.1;
  EXPECT_NE(message(paper_msttr(), c).find("(grown by uncertainty.footprint)"), std::string::npos);
  // The default configuration: every body's box covered, for boxes of any size (the proof is exact).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    mcbf::MsttrParams p;
    p.l1 = 2.4 + 1.8 * u(rng);
    p.l2 = 4.0 + 5.0 * u(rng);
    p.tractor = {p.l1 + 0.6 + 0.8 * u(rng), 0.6 + 0.8 * u(rng), 1.9 + 0.7 * u(rng)};
    p.trailer = {p.l2 + 0.6 + 0.8 * u(rng), 0.6 + 0.8 * u(rng), 1.9 + 0.7 * u(rng)};
    const Msttr model(p);
    const mcbf::SafetyFilterConfig d = mcbf::default_config(model);
    EXPECT_EQ(message(model, d), "") << "trial " << trial;
    for (int b = 0; b < mcbf::kNumBodies; ++b) {
      std::vector<mcbf::AxisDisc> discs;
      for (const auto& point : d.points)
        if (point.body == static_cast<Body>(b)) discs.push_back({point.offset, point.clearance});
      EXPECT_FALSE(mcbf::uncovered_point(model.footprint(static_cast<Body>(b)), discs).has_value()) << trial;
    }
  }
}

TEST(SafetyFilter, DefaultConfigurationGainsFollowEachPointsDegree) {
  // The footprint covering of the default boxes: 4 tractor discs, none at the rear axle, so each has
  // degree 2 with the first two levels [1, 2] and the speed term; 5 trailer discs of degree 2, [4, 4].
  const MsttrFilter f(Msttr{}, mcbf::default_config(Msttr{}));
  const mcbf::SafetyFilterConfig& c = f.config();
  ASSERT_EQ(c.points.size(), 9u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(f.point_degree(i), 2) << i;
    const bool tractor = c.points[i].body == Body::kTractor;
    EXPECT_EQ(c.points[i].gains.values(), tractor ? (std::vector<double>{1, 2}) : (std::vector<double>{4, 4})) << i;
    EXPECT_EQ(c.points[i].speed_weight, 1.0) << i;  // the longitudinal input enters neither row
  }
  EXPECT_TRUE(f.gains_theorem_backed());
  const SsttrFilter g(Ssttr{}, mcbf::default_config(Ssttr{}));
  for (int i = 0; i < g.num_points(); ++i)
    EXPECT_EQ(g.point_degree(i), g.config().points[i].body == Body::kTractor ? 1 : 2) << i;
}

TEST(SafetyFilter, PaperLiteralGainsAreFlagged) {
  mcbf::SafetyFilterConfig c = mcbf::paper_config(paper_msttr());
  c.points[0].gains = Gains::coefficients({1, 2, 2});
  const MsttrFilter f(paper_msttr(), c);
  EXPECT_FALSE(f.gains_theorem_backed());
  ASSERT_EQ(f.gain_warnings().size(), 1u);
  EXPECT_NE(f.gain_warnings()[0].find("tractor[0]"), std::string::npos);
  MsttrFilter::Result r;
  const Obstacle o{20, 0.5, 1};
  // The paper's filter (no backup check): its guarantee is Theorem 2's, which needs the gains.
  mcbf::SafetyFilterConfig paper = c;
  paper.backup.enabled = false;
  MsttrFilter g(paper_msttr(), paper);
  g.filter(cruising(), ObstacleView{&o, 1}, Msttr::Input::Zero(), r);
  EXPECT_FALSE(r.gains_theorem_backed);
  EXPECT_FALSE(r.guarantee_holds());
  // With the backup check (the default) the guarantee is the verified trajectory's, whatever the gains.
  MsttrFilter checked(paper_msttr(), c);
  checked.filter(cruising(), ObstacleView{&o, 1}, Msttr::Input::Zero(), r);
  EXPECT_FALSE(r.gains_theorem_backed);
  EXPECT_TRUE(r.guarantee_holds());
  // Equivalent nested and coefficient gains give identical rows.
  EXPECT_EQ(Gains::nested({1, 2, 2}).coefficients(), (std::vector<double>{4, 8, 5}));
  EXPECT_TRUE(Gains::coefficients({4, 8, 5}).theorem_backed());
  EXPECT_FALSE(Gains::coefficients({1, 2, 2}).theorem_backed());
}

TEST(SafetyFilter, NominalPassesWhenSafeAndRowsHoldOtherwise) {
  MsttrFilter f(paper_msttr(), mcbf::paper_config(paper_msttr()));
  MsttrFilter::Result r;
  const Obstacle far{200, 50, 1};
  const Msttr::Input u_nom(0.5, 0.2, -0.1);
  EXPECT_EQ(f.filter(cruising(), ObstacleView{&far, 1}, u_nom, r), SafetyStatus::kOk);
  EXPECT_LT((r.u_safe - u_nom).norm(), 1e-12);
  EXPECT_TRUE(r.guarantee_holds());
  // Straight at an obstacle 14.2 m ahead (J = 0 violates the row for D in (1.3, 14.7) m at 4 m/s,
  // bounded inputs satisfy it for D > 13.3 m): the nominal must change, the rows must hold.
  const Obstacle ahead{14.2, 0.3, 1};
  EXPECT_EQ(f.filter(cruising(), ObstacleView{&ahead, 1}, Msttr::Input::Zero(), r), SafetyStatus::kOk);
  EXPECT_GT(r.u_safe.norm(), 1e-3);
  EXPECT_GT(r.num_active_rows, 0);
  const Msttr::Input umax = Msttr{}.input_max();
  for (int l = 0; l < Msttr::kNu; ++l) EXPECT_LE(std::fabs(r.u_safe[l]), umax[l] * (1 + 1e-12));
  ASSERT_EQ(r.num_barriers, 2 + 10);  // two obstacle barriers, two per limit of |δ1|, |δ2|, |ψ|, |v|, |a|
  for (int i = 0; i < r.num_barriers; ++i) {
    EXPECT_GE(r.barriers[i].margin, -1e-8 * (1 + std::fabs(r.barriers[i].b))) << f.barrier_name(r.barriers[i].id);
    if (r.barriers[i].active) EXPECT_GE(r.barriers[i].multiplier, 0.0);
  }
  EXPECT_EQ(f.barrier_name(r.barriers[0].id), "tractor[0]:obstacle[0]");
  EXPECT_EQ(f.barrier_name(r.barriers[1].id), "trailer[0]:obstacle[0]");
  EXPECT_EQ(f.barrier_name(r.barriers[2].id), "delta1_max:upper");
  EXPECT_EQ(f.barrier_name(r.barriers[7].id), "psi_max:lower");
}

TEST(SafetyFilter, StatusesForBadInput) {
  MsttrFilter f(paper_msttr(), mcbf::paper_config(paper_msttr()));
  MsttrFilter::Result r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Obstacle ok{30, 0, 1};
  Msttr::State x = cruising();
  x[Msttr::kTheta] = nan;
  EXPECT_EQ(f.filter(x, ObstacleView{&ok, 1}, Msttr::Input(5, 0, 0), r), SafetyStatus::kInvalidState);
  EXPECT_EQ(r.u_safe[0], Msttr{}.input_max()[0]);  // the nominal, clipped: not filtered
  EXPECT_FALSE(mcbf::is_filtered(r.status));
  EXPECT_EQ(f.filter(cruising(), ObstacleView{&ok, 1}, Msttr::Input(nan, 0, 0), r), SafetyStatus::kInvalidNominal);
  EXPECT_TRUE(r.nominal_invalid);
  EXPECT_TRUE(r.u_safe.allFinite());
  const Obstacle bad[3] = {{30, 0, 1}, {nan, 0, 1}, {10, 0, 0.0}};
  EXPECT_EQ(f.filter(cruising(), ObstacleView{bad, 3}, Msttr::Input::Zero(), r), SafetyStatus::kInvalidObstacle);
  EXPECT_EQ(r.num_obstacles_invalid, 2);
  EXPECT_EQ(r.num_obstacles_used, 1);
  // Over capacity: status, the nearest obstacles are kept, the rest counted.
  std::vector<Obstacle> many;
  for (int k = 0; k < 11; ++k) many.push_back({100.0 - 8 * k, 40.0, 1});
  EXPECT_EQ(f.filter(cruising(), ObstacleView{many.data(), 11}, Msttr::Input::Zero(), r),
            SafetyStatus::kTooManyObstacles);
  EXPECT_EQ(r.num_obstacles_used, 8);
  EXPECT_EQ(r.num_obstacles_ignored, 3);
  for (int i = 0; i < r.num_barriers; ++i)
    if (r.barriers[i].id.kind == mcbf::BarrierKind::kObstacle) EXPECT_GE(r.barriers[i].id.obstacle, 3);
  // Already inside the safety distance: flagged, still filtered.
  const Obstacle close{2, 0.5, 1};
  f.filter(cruising(), ObstacleView{&close, 1}, Msttr::Input::Zero(), r);
  EXPECT_TRUE(r.inside_safety_distance);
  EXPECT_FALSE(r.in_level_sets);
  EXPECT_TRUE(mcbf::is_filtered(r.status));
  // v = 0: the trailer loses authority.
  const Obstacle side{-5.5, 3, 1};
  f.filter(cruising(0.0), ObstacleView{&side, 1}, Msttr::Input::Zero(), r);
  EXPECT_TRUE(r.authority_lost);
  EXPECT_TRUE(r.barriers[1].authority_lost);
}

TEST(SafetyFilter, RelaxedWhenInfeasibleAndBoundsStayHard) {
  // 10 m/s straight at an obstacle 20 m ahead: moving straight, h = (D − vt)² − d², so the row is
  // 2D·J <= 10v² − 16Dv + 4(D² − d²) = −584 m²/s³: J <= −14.6 m/s³, beyond |J| <= 2.5.
  MsttrFilter f(paper_msttr(), mcbf::paper_config(paper_msttr()));
  MsttrFilter::Result r;
  const Obstacle wall[1] = {{20.0, 0, 1}};
  const SafetyStatus s = f.filter(cruising(10.0), ObstacleView{wall, 1}, Msttr::Input::Zero(), r);
  EXPECT_EQ(s, SafetyStatus::kRelaxed);
  EXPECT_TRUE(r.relaxed);
  EXPECT_GT(r.slack, 0.0);
  EXPECT_FALSE(r.guarantee_holds());
  EXPECT_NEAR(r.barriers[0].b, 10 * 100 - 16 * 20 * 10 + 4 * (400 - 4.6 * 4.6), 1e-9);
  EXPECT_NEAR(r.u_safe[Msttr::kJerk], -Msttr{}.input_max()[Msttr::kJerk], 1e-12);
  const Msttr::Input umax = Msttr{}.input_max();
  for (int l = 0; l < Msttr::kNu; ++l) EXPECT_LE(std::fabs(r.u_safe[l]), umax[l] * (1 + 1e-12));
  // Every row holds up to the slack, rows normalised and their right sides clamped to what the bounds
  // can reach: â·w − s <= clamp(b/|a|, −reach − 1, reach + 1), reach = Σ|â_l| w_max,l.
  for (int i = 0; i < r.num_barriers; ++i) {
    const auto& b = r.barriers[i];
    const double n = b.a.norm();
    if (n == 0.0) continue;
    const double reach = (b.a.cwiseAbs() / n).dot(umax);
    const double rhs = std::clamp(b.b / n, -reach - 1.0, reach + 1.0);
    EXPECT_LE(b.a.dot(r.w_safe) / n - r.slack, rhs + 1e-9 * (1 + std::fabs(rhs)));
  }
  // Here the row asks J <= −14.6 and the bound allows −2.5: clamped to J <= −3.5, so with J at its bound
  // the slack is the 1 m/s³ beyond what the bounds can reach (penalty 1e6: to 1e-5).
  EXPECT_NEAR(r.slack, 1.0, 1e-5);
}

TEST(SafetyFilter, SsttrWorksInTheAffineInput) {
  SsttrFilter f(paper_ssttr(), mcbf::paper_config(paper_ssttr()));
  SsttrFilter::Result r;
  Ssttr::State x = Ssttr::State::Zero();
  x[Ssttr::kV] = 4.0;
  const Obstacle ahead{14, 0.5, 1};
  EXPECT_EQ(f.filter(x, ObstacleView{&ahead, 1}, Ssttr::Input::Zero(), r), SafetyStatus::kOk);
  EXPECT_NEAR(r.u_safe[Ssttr::kDelta1], std::atan(r.w_safe[Ssttr::kTanDelta1]), 1e-15);
  EXPECT_LE(std::fabs(r.u_safe[Ssttr::kDelta1]), Ssttr{}.input_max()[Ssttr::kDelta1] * (1 + 1e-12));
}

TEST(SafetyFilter, FilterAllocatesNothing) {
  MsttrFilter f(paper_msttr(), mcbf::paper_config(paper_msttr()));
  SsttrFilter g(paper_ssttr(), mcbf::paper_config(paper_ssttr()));
  MsttrFilter::Result r;
  SsttrFilter::Result rs;
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < 12; ++k) obstacles.push_back({6.0 + 3 * k, (k % 3 - 1) * 2.5, 1, 0.1, 0});
  const Obstacle wall[1] = {{20.0, 0, 1}};
  Ssttr::State xs = Ssttr::State::Zero();
  xs[Ssttr::kV] = 5.0;
  mcbf::test::AllocationCounter counter;
  for (int n = 0; n <= 12; ++n) {
    f.filter(cruising(), ObstacleView{obstacles.data(), n}, Msttr::Input(0.1, 0.2, 0.0), r);
    g.filter(xs, ObstacleView{obstacles.data(), n}, Ssttr::Input(0.1, 0.2), rs);
  }
  f.filter(cruising(10.0), ObstacleView{wall, 1}, Msttr::Input::Zero(), r);  // relaxed path
  const SafetyStatus relaxed = r.status;
  f.filter(cruising(), ObstacleView{wall, 1}, Msttr::Input(std::nan(""), 0, 0), r);
  const std::size_t allocations = counter.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(relaxed, SafetyStatus::kRelaxed);
}

// A box, a wall and a polygon: one barrier per point each, never above the same barrier of the exact
// distance to the core (h = φ(S), φ increasing), and a disc keeps the disc's own barrier.
TEST(SafetyFilterShapes, OneConservativeBarrierPerPointAndShape) {
  MsttrFilter f(paper_msttr(), mcbf::paper_config(paper_msttr()));
  MsttrFilter::Result r;
  const mcbf::Point2<double> corners[4] = {{14, 2}, {12, 5}, {9, 4}, {10, 1.5}};
  const Obstacle shapes[4] = {Obstacle::box(12.0, -3.0, 0.3, 6.0, 2.5), Obstacle::segment(5, 6, 25, 7, 0.2),
                              Obstacle::polygon(corners, 4), Obstacle::disc(30, 0, 1.5)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Msttr model{};
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Msttr::State x = cruising(2.0 + 2.0 * u(rng));
    x[Msttr::kX1] = 12.0 + 8.0 * u(rng);
    x[Msttr::kY1] = 2.0 * u(rng);
    x[Msttr::kTheta] = 0.5 * u(rng);
    x[Msttr::kPsi] = 0.3 * u(rng);
    f.evaluate(x, ObstacleView{shapes, 4}, r);
    ASSERT_EQ(r.num_barriers, 2 * 4 + 10);
    for (int i = 0; i < r.num_barriers; ++i) {
      const auto& b = r.barriers[i];
      if (b.id.kind != mcbf::BarrierKind::kObstacle) continue;
      const Obstacle& o = shapes[b.id.obstacle];
      const auto& point = f.config().points[b.id.spec];
      const mcbf::Point2<double> p = model.body_point<double>(x, point.body, point.offset);
      const double d = point.clearance + o.radius;
      const double exact = mcbf::signed_distance(o, p) + o.radius;  // to the core
      if (o.is_disc()) {
        EXPECT_NEAR(b.h, std::pow(exact, 2) - d * d, 1e-9 * (1 + std::abs(b.h)));
      } else {
        EXPECT_LE(b.h, mcbf::shape_barrier_of_distance(exact, d) + 1e-9) << f.barrier_name(b.id);
        const double worse = exact - 0.1 - 0.03 * std::abs(exact);  // the bound's largest gap, and more
        EXPECT_GE(b.h, mcbf::shape_barrier_of_distance(worse, d)) << f.barrier_name(b.id);  // and tight
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 300 * 8);
}

}  // namespace
