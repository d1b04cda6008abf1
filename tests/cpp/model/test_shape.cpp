// Obstacle shapes: the exact signed distance against independent computations (a box against the
// footprint distance of geometry.hpp, a segment and a polygon against dense samples of their
// boundary), motion, and validation that names what is wrong.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "mcbf/model/geometry.hpp"

namespace {

using mcbf::Obstacle;
using mcbf::Point2;

// A random convex polygon: n points on an ellipse at sorted random angles (strictly convex,
// counter-clockwise), turned and placed at random.
Obstacle random_polygon(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Obstacle s;
  s.kind = mcbf::ShapeKind::kPolygon;
  s.x = -10 + 20 * u(rng), s.y = -10 + 20 * u(rng), s.heading = -M_PI + 2 * M_PI * u(rng), s.radius = 0.0;
  s.num_vertices = n;
  const double a = 0.5 + 5 * u(rng), b = 0.5 + 5 * u(rng);
  double angles[mcbf::kMaxShapeVertices];
  for (;;) {  // angles at least 0.05 rad apart, so no two vertices (nearly) coincide
    for (int i = 0; i < n; ++i) angles[i] = 2 * M_PI * u(rng);
    std::sort(angles, angles + n);
    bool apart = angles[0] + 2 * M_PI - angles[n - 1] > 0.05;
    for (int i = 1; i < n; ++i) apart = apart && angles[i] - angles[i - 1] > 0.05;
    if (apart) break;
  }
  for (int i = 0; i < n; ++i) s.vertices[i] = {a * std::cos(angles[i]), b * std::sin(angles[i])};
  return s;
}

// The distance from p to the shape's boundary by dense samples of it (an independent, slow
// computation): the core's edges sampled every few millimetres, minus the radius.
double sampled_boundary_distance(const Obstacle& s, const Point2<double>& p) {
  const int n = s.num_vertices;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < (n == 2 ? 1 : n); ++i) {
    const Point2<double> a = s.vertex(i), b = s.vertex((i + 1) % n);
    const int samples = 4000;
    for (int j = 0; j <= samples; ++j) {
      const double t = static_cast<double>(j) / samples;
      best = std::min(best, std::hypot(p.x - (a.x + t * (b.x - a.x)), p.y - (a.y + t * (b.y - a.y))));
    }
  }
  return best;
}

TEST(ObstacleShape, BoxDistanceEqualsTheFootprintDistance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double length = 0.2 + 12 * u(rng), width = 0.2 + 4 * u(rng), heading = -4 + 8 * u(rng);
    const Obstacle box = Obstacle::box(-5 + 10 * u(rng), -5 + 10 * u(rng), heading, length, width);
    const Point2<double> p{-12 + 24 * u(rng), -12 + 24 * u(rng)};
    // geometry.hpp's rectangle: `ahead` and `behind` of the pose along its heading.
    const mcbf::Footprint f{0.5 * length, 0.5 * length, width};
    const double expected = mcbf::signed_distance(mcbf::Pose2<double>{box.x, box.y, heading}, f, p);
    ASSERT_NEAR(mcbf::signed_distance(box, p), expected, 1e-9) << "trial " << trial;
  }
}

TEST(ObstacleShape, DiscSegmentAndPolygonAgainstSamplesOfTheirBoundary) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 600; ++trial) {
    Obstacle s;
    switch (trial % 3) {
      case 0: s = Obstacle::disc(-5 + 10 * u(rng), -5 + 10 * u(rng), 0.1 + 3 * u(rng)); break;
      case 1:
        s = Obstacle::segment(-8 + 16 * u(rng), -8 + 16 * u(rng), -8 + 16 * u(rng), -8 + 16 * u(rng), 0.6 * u(rng));
        break;
      default: s = random_polygon(rng, 3 + trial % 6); break;
    }
    ASSERT_NO_THROW(s.validate("shape")) << "trial " << trial;
    const Point2<double> p{-14 + 28 * u(rng), -14 + 28 * u(rng)};
    const double d = mcbf::signed_distance(s, p);
    if (s.num_vertices == 1) {
      EXPECT_NEAR(d, std::hypot(p.x - s.x, p.y - s.y) - s.radius, 1e-12);
      continue;
    }
    // |signed distance + radius| is the distance to the core's boundary, sampled to < 4 mm / 4000.
    const double boundary = sampled_boundary_distance(s, p);
    EXPECT_NEAR(std::abs(d + s.radius), boundary, 1e-3 * (1.0 + boundary) / 1000 + 2e-3) << "trial " << trial;
    EXPECT_LE(std::abs(d + s.radius), boundary + 1e-9) << "trial " << trial;  // the exact one is the minimum
  }
}

TEST(ObstacleShape, InsideIsNegativeOutsideIsPositive) {
  const Obstacle box = Obstacle::box(1.0, 2.0, 0.3, 4.0, 2.0);
  EXPECT_NEAR(mcbf::signed_distance(box, {1.0, 2.0}), -1.0, 1e-12);  // the centre: 1 m from the long sides
  const Obstacle wall = Obstacle::segment(0, 0, 10, 0, 0.4);
  EXPECT_NEAR(mcbf::signed_distance(wall, {5.0, 0.1}), -0.1, 1e-12);
  EXPECT_NEAR(mcbf::signed_distance(wall, {5.0, 3.0}), 2.8, 1e-12);
  EXPECT_NEAR(mcbf::signed_distance(wall, {13.0, 4.0}), 5.0 - 0.2, 1e-12);  // beyond the end: to the end point
  Obstacle rounded = box;
  rounded.radius = 0.5;
  EXPECT_NEAR(mcbf::signed_distance(rounded, {1.0, 2.0}), -1.5, 1e-12);
}

TEST(ObstacleShape, AMovingTurningShapeIsItsAdvancedCopy) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    Obstacle s = random_polygon(rng, 3 + trial % 6);
    s.vx = -2 + 4 * u(rng), s.vy = -2 + 4 * u(rng), s.yaw_rate = -1 + 2 * u(rng);
    const double dt = 3 * u(rng);
    const Point2<double> p{-14 + 28 * u(rng), -14 + 28 * u(rng)};
    EXPECT_NEAR(mcbf::signed_distance(s, p, dt), mcbf::signed_distance(s.advanced(dt), p), 1e-9);
    const Point2<double> v = s.vertex(0, dt), w = s.advanced(dt).vertex(0);
    EXPECT_NEAR(v.x, w.x, 1e-12);
    EXPECT_NEAR(v.y, w.y, 1e-12);
  }
}

TEST(ObstacleShape, ValidateNamesWhatIsWrong) {
  auto message = [](const Obstacle& s) {
    try {
      s.validate("obstacles[3]");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  Obstacle box = Obstacle::box(0, 0, 0, 4, 2);
  EXPECT_EQ(message(box), "valid");
  Obstacle bad = box;
  bad.heading = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(bad), "obstacles[3].heading = nan: expected a finite number");
  bad = box;
  std::swap(bad.vertices[1], bad.vertices[3]);  // clockwise
  EXPECT_NE(message(bad).find("not convex and counter-clockwise there"), std::string::npos) << message(bad);
  bad = Obstacle::box(0, 0, 0, 4, 2);  // a dent in the top edge: counter-clockwise but not convex
  bad.num_vertices = 5;
  bad.vertices[0] = {2.0, 1.0};
  bad.vertices[1] = {0.0, 0.2};
  bad.vertices[2] = {-2.0, 1.0};
  bad.vertices[3] = {-2.0, -1.0};
  bad.vertices[4] = {2.0, -1.0};
  EXPECT_EQ(message(bad), "obstacles[3].vertices[1]: the core is not convex and counter-clockwise there");
  bad = box;
  bad.num_vertices = 9;
  EXPECT_EQ(message(bad), "obstacles[3].num_vertices = 9: expected 1 to 8");
  EXPECT_FALSE(bad.is_valid());
  EXPECT_EQ(message(Obstacle::disc(0, 0, 0.0)), "obstacles[3].radius = 0: a disc needs a radius > 0");
  EXPECT_EQ(message(Obstacle::segment(1, 1, 1, 1, 0.2)), "obstacles[3]: a segment's two ends are the same point");
  bad = box;
  bad.radius = -0.1;
  EXPECT_EQ(message(bad), "obstacles[3].radius = -0.1: expected a number >= 0");
  EXPECT_TRUE(Obstacle::segment(0, 0, 5, 0, 0.0).is_valid());  // a line of no thickness is a wall too
}

// The rectangle-to-shape distance against independent computations: apart, the least exact
// point-to-shape distance over dense samples of the rectangle's boundary (and the least rectangle
// distance over samples of the shape's); overlapping, the least separating translation over 20,000
// directions, from the support functions (h_A(u) + h_B(-u)).
TEST(ObstacleShape, RectangleDistanceAgainstSamplesAndSupportFunctions) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int apart = 0, overlapping = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    Obstacle s;
    switch (trial % 4) {
      case 0: s = Obstacle::disc(-4 + 8 * u(rng), -4 + 8 * u(rng), 0.2 + 2 * u(rng)); break;
      case 1:
        s = Obstacle::segment(-6 + 12 * u(rng), -6 + 12 * u(rng), -6 + 12 * u(rng), -6 + 12 * u(rng), 0.4 * u(rng));
        break;
      case 2:
        s = Obstacle::box(-4 + 8 * u(rng), -4 + 8 * u(rng), 6 * u(rng), 0.5 + 8 * u(rng), 0.5 + 3 * u(rng));
        break;
      default: s = random_polygon(rng, 3 + trial % 6), s.x *= 0.4, s.y *= 0.4; break;
    }
    const mcbf::Pose2<double> pose{-4 + 8 * u(rng), -4 + 8 * u(rng), -M_PI + 2 * M_PI * u(rng)};
    const mcbf::Footprint f{0.5 + 6 * u(rng), 0.5 + 2 * u(rng), 0.5 + 2.5 * u(rng)};
    const double d = mcbf::signed_distance(pose, f, s);
    const auto corners = mcbf::footprint_corners(pose, f);
    if (d > 0.0) {
      ++apart;
      double sampled = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 4; ++i) {
        const auto& p = corners[i];
        const auto& q = corners[(i + 1) % 4];
        for (int j = 0; j <= 3000; ++j) {
          const double t = j / 3000.0;
          sampled = std::min(sampled, mcbf::signed_distance(s, {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)}));
        }
      }
      // The rectangle's boundary sampled every < 3 mm: the sampled least is above the exact, by little.
      EXPECT_LE(d, sampled + 1e-9) << "trial " << trial;
      EXPECT_GE(d, sampled - 5e-3) << "trial " << trial;
    } else {
      ++overlapping;
      // Penetration depth of the cores by support functions, plus the radius.
      double depth = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 20000; ++k) {
        const double th = 2 * M_PI * k / 20000, ux = std::cos(th), uy = std::sin(th);
        double ha = -std::numeric_limits<double>::infinity(), hb = ha;
        for (const auto& p : corners) ha = std::max(ha, ux * p.x + uy * p.y);
        for (int i = 0; i < s.num_vertices; ++i) {
          const auto v = s.vertex(i);
          hb = std::max(hb, -(ux * v.x + uy * v.y));
        }
        depth = std::min(depth, ha + hb);
      }
      const double expected = -(depth + s.radius);
      // The least over sampled directions is above the least over all (the exact depth) by at most
      // the support functions' slope (< 15 m) × the sampling step (π/10000 rad): < 5 mm.
      EXPECT_GE(d, expected - 1e-9) << "trial " << trial;
      EXPECT_LE(d, expected + 5e-3) << "trial " << trial;
    }
  }
  EXPECT_GT(apart, 300);
  EXPECT_GT(overlapping, 300);
}

}  // namespace
