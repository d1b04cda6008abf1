// Progress along the path (PathProgress): the located reference time of a state on the reference is
// its own time; a state off the path is located at the foot of the perpendicular, with its distance;
// the windowed search follows a vehicle and matches the full search; no allocation after the first
// call. The oracle is a brute-force search over a fine resampling of the same trajectory.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "allocation_counter.hpp"
#include "mcbf/tracking/progress.hpp"
#include "turn90_path.hpp"

namespace mcbf {
namespace {

ReferenceConfig turn90() { return test::turn90_path(8.0); }

/// The closest point by brute force: the reference sampled every 1 ms.
PathLocation brute_force(const Reference<Msttr>& ref, const Msttr::State& x) {
  PathLocation best;
  double best_d = std::numeric_limits<double>::infinity();
  for (double t = 0.0; t <= ref.duration(); t += 1e-3) {
    const Msttr::State xr = ref.state(t);
    const double d = std::hypot(xr[Msttr::kX1] - x[Msttr::kX1], xr[Msttr::kY1] - x[Msttr::kY1]);
    if (d < best_d) best_d = d, best.time = t, best.distance = d;
  }
  return best;
}

TEST(PathProgress, StatesOnTheReferenceAreLocatedAtTheirOwnTime) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  PathProgress<Msttr> progress(ref);
  for (double t = 0.0; t < ref.duration() - 1.0; t += 0.37) {
    const PathLocation& p = progress.locate(ref.state(t));
    EXPECT_NEAR(p.time, t, 2e-3) << t;  // the polyline's chord error between 0.01 s vertices
    EXPECT_LT(p.distance, 1e-4) << t;
  }
  // The arc length at the end is the path's length (the reference stops at its end, to within the
  // speed profile's last cell).
  const PathLocation& end = progress.locate(ref.state(ref.duration()));
  EXPECT_NEAR(end.arc_length, ref.grid_distance().back(), 1e-9);
  EXPECT_NEAR(end.arc_length, ref.path().length(), 0.01);
}

TEST(PathProgress, OffsetStatesMatchABruteForceSearch) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  PathProgress<Msttr> progress(ref);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lateral(-3.0, 3.0), jitter(-0.5, 0.5);
  // A vehicle that drives along next to the path, offset sideways: each call uses the window about
  // the previous location, and must find what the full search finds.
  for (double t = 0.0; t < ref.duration() - 2.0; t += 0.2) {
    Msttr::State x = ref.state(t);
    const double h = x[Msttr::kTheta], off = lateral(rng), along = jitter(rng);
    x[Msttr::kX1] += along * std::cos(h) - off * std::sin(h);
    x[Msttr::kY1] += along * std::sin(h) + off * std::cos(h);
    const PathLocation& p = progress.locate(x);
    const PathLocation b = brute_force(ref, x);
    EXPECT_NEAR(p.distance, b.distance, 2e-3) << t;
    if (b.distance < 7.0)  // inside the arc's radius the foot is unique
      EXPECT_NEAR(p.time, b.time, 0.02) << t;
  }
}

TEST(PathProgress, WindowedSearchAllocatesNothingAndResetSearchesEverything) {
  const Msttr model;
  const Reference<Msttr> ref(model, turn90());
  PathProgress<Msttr> progress(ref);
  progress.locate(ref.state(0.0));
  test::AllocationCounter counter;
  for (double t = 0.0; t < 10.0; t += 0.2) progress.locate(ref.state(t));
  EXPECT_EQ(counter.count(), 0u);
  // Jump 15 s ahead: the window (15 m ahead) cannot reach it, reset() finds it again.
  const double far = 16.0;
  EXPECT_GT(std::abs(progress.locate(ref.state(far)).time - far), 1.0);
  progress.reset();
  EXPECT_NEAR(progress.locate(ref.state(far)).time, far, 2e-3);
}

}  // namespace
}  // namespace mcbf
