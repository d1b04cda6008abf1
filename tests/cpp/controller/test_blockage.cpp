// The blockage monitor on hand-made progress series: blocked after blocked_after s without a step of
// min_progress while the filter intervenes; a vehicle edging forward slower than min_progress per
// blocked_after stays blocked (a creep is not progress), while a jump far along the path is
// progress; one released by the filter is unblocked within the step that is real progress; at the path's end, off it,
// blocked without the filter.

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mcbf
