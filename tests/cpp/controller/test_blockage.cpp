// The blockage monitor on hand-made progress series: blocked after blocked_after s without a step of
// min_progress while the filter intervenes; a vehicle edging forward slower than min_progress per
// blocked_after stays blocked (a creep is not progress), while a jump far along the path is
// progress; one released by the filter is unblocked within the step that is real progress; at the path's end, off it,
// blocked without the filter; under a declared position error, noisy readings are neither progress nor
// a stall.

#include <gtest/gtest.h>

#include <random>

#include "mcbf/controller/blockage.hpp"

namespace mcbf {
namespace {

using NoFilter = SafetyResult<3, 4, 3>;  // no barriers: nothing to name

struct Series {
  ProgressSpec spec{};  // blocked_after 3 s, min_progress 0.5 m
  BlockageMonitor monitor{spec};
  NoFilter none;
  double t = 0.0;
  /// Steps of 0.1 s for `seconds` at `speed` m/s, the filter intervening or not; the last state.
  const BlockageState& drive(double& s, double speed, double seconds, bool intervened = true, bool at_end = false) {
    const BlockageState* b = nullptr;
    for (int k = 0; k < static_cast<int>(seconds / 0.1 + 0.5); ++k) {
      t += 0.1;
      s += speed * 0.1;
      b = &monitor.update(t, s, false, at_end, intervened, &none);
    }
    return *b;
  }
};

TEST(Blockage, HeldWithoutProgressIsBlockedAfterBlockedAfter) {
  Series m;
  double s = 0.0;
  EXPECT_FALSE(m.drive(s, 4.0, 5.0).blocked);         // driving
  EXPECT_FALSE(m.drive(s, 0.0, 2.9).blocked);         // held, not yet 3 s
  EXPECT_TRUE(m.drive(s, 0.0, 0.3).blocked);          // held 3.2 s
  EXPECT_FALSE(m.drive(s, 0.0, 1.5, false).blocked);  // the filter let go 1.5 s ago: not held by it
}

TEST(Blockage, ACreepIsNotProgress) {
  Series m;
  double s = 0.0;
  m.drive(s, 4.0, 5.0);
  ASSERT_TRUE(m.drive(s, 0.0, 4.0).blocked);
  // 2 cm/s for 60 s: 1.2 m, two steps of min_progress each slower than blocked_after.
  const BlockageState& b = m.drive(s, 0.02, 60.0);
  EXPECT_TRUE(b.blocked);
  EXPECT_GT(b.stalled_for, 60.0);
  // Released: 2 m/s is a step of 0.5 m in 0.25 s; no longer blocked once it is made.
  EXPECT_FALSE(m.drive(s, 2.0, 0.6).blocked);
  EXPECT_LT(m.monitor.state().stalled_for, 0.5);
}

TEST(Blockage, AJumpFarAlongThePathIsProgressNotACreep) {
  Series m;
  double s = 0.0;
  m.drive(s, 4.0, 1.0);
  m.t += 5.0;  // 5 s without a step (the state stream stopped), then the vehicle is 20 m on
  s += 20.0;
  const BlockageState& b = m.monitor.update(m.t, s, false, false, true, &m.none);
  EXPECT_FALSE(b.blocked);
  EXPECT_EQ(b.stalled_for, 0.0);
}

TEST(Blockage, AtThePathsEndButOffItIsBlockedWithoutTheFilter) {
  Series m;
  double s = 0.0;
  m.drive(s, 4.0, 5.0, false);
  EXPECT_FALSE(m.drive(s, 0.0, 4.0, false, false).blocked);  // at rest, nothing holds it: not blocked
  EXPECT_TRUE(m.drive(s, 0.0, 0.1, false, true).blocked);    // but its progress is at the end
}

// Progress read from an estimate whose position error is within ±e (uniform noise on the arc length):
// steps of 0.1 s for `seconds` at `speed`; true when blocked at any update.
bool noisy_drive(BlockageMonitor& monitor, double& t, double& s, double speed, double seconds, double e,
                 std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  NoFilter none;
  bool blocked = false;
  for (int k = 0; k < static_cast<int>(seconds / 0.1 + 0.5); ++k) {
    t += 0.1;
    s += speed * 0.1;
    blocked |= monitor.update(t, s + e * unit(rng), false, false, true, &none).blocked;
  }
  return blocked;
}

TEST(Blockage, UnderADeclaredPositionErrorNoiseIsNeitherProgressNorAStall) {
  const double e = 0.85;      // the Euclidean bound of 0.6 m per axis
  const double creep = 0.02;  // a vehicle rocking about rest drifts a few cm/s: a creep, not progress
  int fooled = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    // Read through the noise, the exact rule takes a reading that the noise carried a metre on, after
    // a step that looks fast, for progress: the stall clock restarts again and again.
    {
      BlockageMonitor monitor{ProgressSpec{}};
      std::mt19937_64 rng(seed);
      double t = 0.0, s = 10.0;
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      NoFilter none;
      for (int k = 0; k < 600; ++k) {
        t += 0.1;
        s += creep * 0.1;
        if (k >= 300 && !monitor.update(t, s + e * unit(rng), false, false, true, &none).blocked) ++fooled;
        if (k < 300) monitor.update(t, s + e * unit(rng), false, false, true, &none);
      }
    }
    // The rule that knows the bound says blocked within its grown window and stays so.
    BlockageMonitor monitor{ProgressSpec{}};
    monitor.set_position_error(e);
    std::mt19937_64 rng(seed);
    double t = 0.0, s = 10.0;
    noisy_drive(monitor, t, s, creep, 14.0, e, rng);  // the window: 3 s × (0.5 + 1.7) / 0.5 = 13.2 s
    EXPECT_TRUE(monitor.state().blocked) << "seed " << seed;
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    NoFilter none;
    for (int k = 0; k < 600; ++k) {
      t += 0.1;
      s += creep * 0.1;
      EXPECT_TRUE(monitor.update(t, s + e * unit(rng), false, false, true, &none).blocked) << "seed " << seed;
    }
    // A vehicle driving at 1 m/s through the same noise is never blocked.
    BlockageMonitor moving{ProgressSpec{}};
    moving.set_position_error(e);
    double t2 = 0.0, s2 = 0.0;
    EXPECT_FALSE(noisy_drive(moving, t2, s2, 1.0, 60.0, e, rng)) << "seed " << seed;
  }
  EXPECT_GT(fooled, 100);  // of 3,000 updates: what the grown rule is for
}

}  // namespace
}  // namespace mcbf
