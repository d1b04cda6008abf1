// The footprint covering: radii from the closed form, the exact coverage proof against a brute-force
// grid of the box's boundary, and the places it names.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mcbf/model/covering.hpp"

using namespace mcbf;

namespace {

/// Brute force: the largest excess of a boundary point over its nearest disc (> 0: a point outside
/// every disc), on a fine grid of the two long edges and the two short ones.
double worst_excess(const Footprint& f, const std::vector<AxisDisc>& discs, int samples = 4000) {
  double worst = -INFINITY;
  const double w = 0.5 * f.width;
  auto check = [&](double x, double y) {
    double best = INFINITY;
    for (const AxisDisc& d : discs) best = std::min(best, std::hypot(x - d.offset, y) - d.radius);
    worst = std::max(worst, best);
  };
  for (int i = 0; i <= samples; ++i) {
    const double x = -f.behind + (f.ahead + f.behind) * i / samples;
    check(x, w);
    check(x, -w);
    const double y = -w + f.width * i / samples;
    check(-f.behind, y);
    check(f.ahead, y);
  }
  return worst;
}

}  // namespace

TEST(Covering, RadiusOfEqualDiscsIsTheSlicesHalfDiagonal) {
  const Footprint tractor{3.5, 1.0, 2.0};  // 4.5 m x 2 m
  // sqrt((L/2n)² + (W/2)²) for n = 1..4 (the values a reader can check by hand).
  EXPECT_NEAR(covering_radius(tractor, 1), std::sqrt(2.25 * 2.25 + 1.0), 1e-12);
  EXPECT_NEAR(covering_radius(tractor, 1), 2.462, 1e-3);
  EXPECT_NEAR(covering_radius(tractor, 2), 1.505, 1e-3);
  EXPECT_NEAR(covering_radius(tractor, 3), 1.250, 1e-3);
  EXPECT_NEAR(covering_radius(tractor, 4), 1.147, 1e-3);
  const std::vector<AxisDisc> discs = footprint_covering(tractor, 3);
  ASSERT_EQ(discs.size(), 3u);
  EXPECT_NEAR(discs[0].offset, -0.25, 1e-12);  // slice middles of [-1, 3.5]
  EXPECT_NEAR(discs[1].offset, 1.25, 1e-12);
  EXPECT_NEAR(discs[2].offset, 2.75, 1e-12);
}

TEST(Covering, AutomaticCountIsTheFewestWithinTheTolerance) {
  const Footprint tractor{3.5, 1.0, 2.0};
  EXPECT_EQ(covering_disc_count(tractor, 0.30, 16, "t"), 3);  // 1.505 > 1.30 >= 1.250
  EXPECT_EQ(covering_disc_count(tractor, 0.15, 16, "t"), 4);  // 1.250 > 1.15 >= 1.147
  EXPECT_EQ(covering_disc_count(tractor, 2.0, 16, "t"), 1);   // 2.462 <= 3
  // A 12 m x 2.5 m trailer within 15 %: (6/n)² + 1.25² <= 1.4375² gives n >= 8.45.
  EXPECT_EQ(covering_disc_count(Footprint{11.0, 1.0, 2.5}, 0.15, 16, "t"), 9);
  EXPECT_THROW(covering_disc_count(Footprint{30.0, 1.0, 1.0}, 0.01, 16, "t"), std::invalid_argument);
}

TEST(Covering, EqualDiscsCoverEveryRandomBoxAndOneFewerRadiusDoesNot) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> length(0.5, 14.0), width(0.5, 3.5), split(0.0, 1.0);
  std::uniform_int_distribution<int> count(1, 12);
  for (int trial = 0; trial < 300; ++trial) {
    const double l = length(rng), s = split(rng);
    const Footprint f{l * s, l * (1 - s), width(rng)};
    const int n = count(rng);
    std::vector<AxisDisc> discs = footprint_covering(f, n);
    EXPECT_FALSE(uncovered_point(f, discs).has_value()) << "trial " << trial;
    EXPECT_LE(worst_excess(f, discs), 1e-9) << "trial " << trial;
    // Shrunk by 1 mm, a disc no longer reaches its slice's corners: the proof must say so, and the
    // point it names must be outside every disc.
    for (AxisDisc& d : discs) d.radius -= 1e-3;
    const auto gap = uncovered_point(f, discs);
    ASSERT_TRUE(gap.has_value()) << "trial " << trial;
    for (const AxisDisc& d : discs) EXPECT_GT(std::hypot(gap->along - d.offset, gap->across), d.radius);
    EXPECT_GT(worst_excess(f, discs), 0.0);
  }
}

TEST(Covering, ProofAgreesWithBruteForceOnRandomDiscSets) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> offset(-2.0, 5.0), radius(0.3, 3.0);
  std::uniform_int_distribution<int> count(1, 6);
  const Footprint f{3.5, 1.0, 2.0};
  int covered = 0, uncovered = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<AxisDisc> discs(count(rng));
    for (AxisDisc& d : discs) d = AxisDisc{offset(rng), radius(rng)};
    const double excess = worst_excess(f, discs);
    if (std::abs(excess) < 1e-3) continue;  // too close to call on the grid
    const auto gap = uncovered_point(f, discs);
    EXPECT_EQ(gap.has_value(), excess > 0) << "trial " << trial;
    if (gap) {
      ++uncovered;
      for (const AxisDisc& d : discs) EXPECT_GT(std::hypot(gap->along - d.offset, gap->across), d.radius);
    } else {
      ++covered;
    }
  }
  EXPECT_GT(covered, 50);  // both outcomes were exercised
  EXPECT_GT(uncovered, 50);
}

TEST(Covering, NamesTheUncoveredCornerOrEdge) {
  // The paper's tractor disc (3.6 m about the rear axle) misses the front corners of a box reaching
  // 3.5 m ahead and 1 m aside: hypot(3.5, 1) = 3.64 m.
  const Footprint tractor{3.5, 1.0, 2.0};
  const auto front = uncovered_point(tractor, {{0.0, 3.6}});
  ASSERT_TRUE(front.has_value());
  EXPECT_EQ(front->where, "the front-left corner (3.500, 1.000)");
  // The paper's trailer disc (2 m about the axle) misses the front of a box reaching 4.5 m ahead.
  const Footprint trailer{4.5, 1.0, 2.0};
  EXPECT_TRUE(uncovered_point(trailer, {{0.0, 2.0}}).has_value());
  // A gap between two discs is named as the edges between them.
  const auto middle = uncovered_point(tractor, {{0.0, 1.5}, {3.0, 1.5}});
  ASSERT_TRUE(middle.has_value());
  EXPECT_NEAR(middle->along, 1.5, 1e-12);
  EXPECT_NE(middle->where.find("edges 1.500 m ahead"), std::string::npos) << middle->where;
  // Nothing reaches the rear corner.
  const auto rear = uncovered_point(tractor, {{2.0, 2.0}});
  ASSERT_TRUE(rear.has_value());
  EXPECT_EQ(rear->where, "the rear-left corner (-1.000, 1.000)");
  // Discs narrower than the box cover no edge point at all.
  EXPECT_TRUE(uncovered_point(tractor, {{0.0, 0.9}, {1.0, 0.9}, {2.0, 0.9}}).has_value());
}

TEST(Covering, ReferenceDiscReachesTheFarthestCorner) {
  const Footprint tractor{3.5, 1.0, 2.0};
  EXPECT_NEAR(reference_disc_radius(tractor), std::hypot(3.5, 1.0), 1e-8);
  EXPECT_FALSE(uncovered_point(tractor, {{0.0, reference_disc_radius(tractor)}}).has_value());
  const Footprint g = grown_footprint(tractor, 0.1);
  EXPECT_DOUBLE_EQ(g.ahead, 3.6);
  EXPECT_DOUBLE_EQ(g.behind, 1.1);
  EXPECT_DOUBLE_EQ(g.width, 2.2);
}
