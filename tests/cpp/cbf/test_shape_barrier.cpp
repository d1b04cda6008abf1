// The smooth distance to a shape: never above the exact distance to its core (10⁵ random pairs of
// boxes, polygons and segments with points), within its stated bound of it, and its Taylor series
// along a moving point and a moving, turning shape against finite differences of the plain value.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "mcbf/ad/dual.hpp"
#include "mcbf/ad/taylor.hpp"
#include "mcbf/cbf/shape_barrier.hpp"
#include "mcbf/model/geometry.hpp"

namespace {

using mcbf::Obstacle;
using mcbf::Point2;

Obstacle random_shape(std::mt19937& rng, int trial) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double x = -5 + 10 * u(rng), y = -5 + 10 * u(rng);
  switch (trial % 3) {
    case 0: return Obstacle::box(x, y, -M_PI + 2 * M_PI * u(rng), 0.3 + 12 * u(rng), 0.3 + 3 * u(rng));
    case 1: {
      const double a = 2 * M_PI * u(rng), l = 0.5 + 15 * u(rng);
      return Obstacle::segment(x, y, x + l * std::cos(a), y + l * std::sin(a), 0.3 * u(rng));
    }
    default: {
      Obstacle s;
      s.kind = mcbf::ShapeKind::kPolygon;
      s.x = x, s.y = y, s.radius = 0.0, s.heading = 2 * M_PI * u(rng);
      s.num_vertices = 3 + trial % 6;
      double angles[mcbf::kMaxShapeVertices];
      for (;;) {
        for (int i = 0; i < s.num_vertices; ++i) angles[i] = 2 * M_PI * u(rng);
        std::sort(angles, angles + s.num_vertices);
        bool apart = angles[0] + 2 * M_PI - angles[s.num_vertices - 1] > 0.05;
        for (int i = 1; i < s.num_vertices; ++i) apart = apart && angles[i] - angles[i - 1] > 0.05;
        if (apart) break;
      }
      const double a = 0.5 + 5 * u(rng), b = 0.5 + 5 * u(rng);
      for (int i = 0; i < s.num_vertices; ++i) s.vertices[i] = {a * std::cos(angles[i]), b * std::sin(angles[i])};
      return s;
    }
  }
}

TEST(ShapeBarrier, NeverAboveTheExactDistanceAndWithinItsBound) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_gap = 0.0, worst_at = 0.0;
  const char* worst_kind = "";
  int outside = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    const Obstacle s = random_shape(rng, trial);
    const mcbf::SupportPlanes planes(s);
    ASSERT_LE(planes.count, mcbf::kMaxSupportPlanes);
    // Points around the shape, out to 4 m from its bounding disc (and inside it).
    const double reach = s.bounding_radius() + 4.0, a = 2 * M_PI * u(rng), r = reach * std::sqrt(u(rng));
    const Point2<double> p{s.x + r * std::cos(a), s.y + r * std::sin(a)};
    const double exact = mcbf::signed_distance(s, p) + s.radius;  // to the core
    const double smooth = mcbf::smooth_core_distance(s, planes, p);
    ASSERT_LE(smooth, exact + 1e-12) << "trial " << trial << " (" << mcbf::to_string(s.kind) << ")";
    if (exact > 0.0) {
      ++outside;
      const double bound = (1 - std::cos(mcbf::kSupportStep / 2)) * exact +
                           std::log(static_cast<double>(planes.count)) / mcbf::kSupportSharpness;
      ASSERT_GE(smooth, exact - bound - 1e-12) << "trial " << trial;
      // The gap where it matters: near the safety distance of a vehicle's disc (0.5 to 2.5 m).
      if (exact < 2.5 && exact > 0.5 && exact - smooth > worst_gap) {
        worst_gap = exact - smooth;
        worst_at = exact;
        worst_kind = mcbf::to_string(s.kind);
      }
    }
  }
  std::printf("smooth distance: %d points outside; largest gap between 0.5 and 2.5 m: %.4f m at %.3f m from a %s\n",
              outside, worst_gap, worst_at, worst_kind);
  EXPECT_GT(outside, 50000);
  EXPECT_LT(worst_gap, 0.1);
}

TEST(ShapeBarrier, ExactOnAFaceUpToTheSmoothing) {
  const Obstacle box = Obstacle::box(0, 0, 0, 10, 2);
  const mcbf::SupportPlanes planes(box);
  EXPECT_EQ(planes.count, 4 + 4 * 7);  // four edges, each corner's right angle cut in eight
  const double face = mcbf::smooth_core_distance(box, planes, {0.0, 2.5});
  EXPECT_LE(face, 1.5);
  EXPECT_GE(face, 1.5 - std::log(static_cast<double>(planes.count)) / mcbf::kSupportSharpness - 1e-12);
}

// Derivatives of S(p(t), t) for a point on a cubic path and a shape moving and turning.
TEST(ShapeBarrier, SeriesMatchesFiniteDifferencesOfTheValue) {
  constexpr int R = 4;
  using Series = mcbf::Taylor<mcbf::Dual<2>, R>;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Obstacle s = random_shape(rng, trial);
    // Speeds of a yard (a few m/s): finite differences of the third derivative need the seams of
    // neighbouring planes (curvature up to β sin²(step/2)) crossed slowly enough to resolve.
    s.vx = -1 + 2 * u(rng), s.vy = -1 + 2 * u(rng), s.yaw_rate = trial % 2 ? -0.5 + u(rng) : 0.0;
    const mcbf::SupportPlanes planes(s);
    const double a = 2 * M_PI * u(rng), r = s.bounding_radius() + 0.5 + 3 * u(rng);
    // p(t) = p0 + v t + acc t²/2 + jerk t³/6.
    const double p0[2] = {s.x + r * std::cos(a), s.y + r * std::sin(a)};
    const double v[2] = {-2 + 4 * u(rng), -2 + 4 * u(rng)}, acc[2] = {-1 + 2 * u(rng), -1 + 2 * u(rng)},
                 jerk[2] = {-1 + 2 * u(rng), -1 + 2 * u(rng)};
    auto point = [&](double t) {
      return Point2<double>{p0[0] + v[0] * t + acc[0] * t * t / 2 + jerk[0] * t * t * t / 6,
                            p0[1] + v[1] * t + acc[1] * t * t / 2 + jerk[1] * t * t * t / 6};
    };
    Series px, py;
    px.c[0] = p0[0], px.c[1] = v[0], px.c[2] = acc[0] / 2, px.c[3] = jerk[0] / 6;
    py.c[0] = p0[1], py.c[1] = v[1], py.c[2] = acc[1] / 2, py.c[3] = jerk[1] / 6;
    const Series h = mcbf::smooth_core_distance_series(s, planes, px, py);
    auto f = [&](double t) { return mcbf::smooth_core_distance(s, planes, point(t), t); };
    EXPECT_NEAR(h.c[0].v, f(0.0), 1e-9) << "trial " << trial;
    // Central differences: five-point (O(e⁴)) for the first and second derivatives, O(e²) for the third.
    const double e = 1e-3;
    const double d1 = (-f(2 * e) + 8 * f(e) - 8 * f(-e) + f(-2 * e)) / (12 * e);
    const double d2 = (-f(2 * e) + 16 * f(e) - 30 * f(0) + 16 * f(-e) - f(-2 * e)) / (12 * e * e);
    const double e3 = 2e-3;
    const double d3 = (f(2 * e3) - 2 * f(e3) + 2 * f(-e3) - f(-2 * e3)) / (2 * e3 * e3 * e3);
    const double scale = 1 + std::abs(h.derivative(1).v) + std::abs(h.derivative(2).v);
    EXPECT_NEAR(h.derivative(1).v, d1, 1e-5 * scale) << "trial " << trial;
    EXPECT_NEAR(h.derivative(2).v, d2, 1e-3 * scale) << "trial " << trial;
    EXPECT_NEAR(h.derivative(3).v, d3, 2e-2 * (scale + std::abs(h.derivative(3).v))) << "trial " << trial;
    ++compared;
  }
  EXPECT_EQ(compared, 300);
}

}  // namespace
