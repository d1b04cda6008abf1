// The jerk-limited stop along its own trajectory: from every state it passes through (rounding
// included) a stop without reversing is still known to exist, so that the backup check, which asks
// exactly that when it ends a manoeuvre, never refuses the stop itself. Its optimality and exactness are
// checked against an LP in tests/python/oracle/test_stop_law.py.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mcbf/cbf/backup.hpp"
#include "mcbf/cbf/stop_law.hpp"
#include "mcbf/model/msttr.hpp"

namespace mcbf {
namespace {

TEST(StopLaw, EveryStateOnTheWayStillStopsWithoutReversing) {
  const StopLimits l{0.2, 2.5, 1.0};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> speed(0.0, 6.0), accel(-1.0, 1.0);
  int tested = 0;
  for (int run = 0; run < 500; ++run) {
    double v = speed(rng), a = accel(rng);
    // Slow and braking hard, a reversal can be unavoidable (the jerk cannot release the deceleration
    // within the speed left): the claim is about the states that can still stop.
    if (!stops_without_reversing(v, a, l)) continue;
    ++tested;
    int k = 0;
    for (; k < 200 && (v != 0.0 || a != 0.0); ++k) {
      const double j = stop_jerk(v, a, l);
      ASSERT_LE(std::abs(j), l.jerk_max * (1 + 1e-9));
      // Integrated as the plant does (RK4 at 0.01 s: exact for this polynomial motion, up to rounding).
      for (int i = 0; i < 20; ++i) {
        const double h = 0.01;
        v += a * h + 0.5 * j * h * h;
        a += j * h;
      }
      ASSERT_GE(v, -1e-12) << "run " << run << " period " << k;
      ASSERT_TRUE(stops_without_reversing(v, a, l)) << "run " << run << " period " << k << ": " << v << " " << a;
      if (std::abs(v) < 1e-12 && std::abs(a) < 1e-12) v = a = 0.0;
    }
    EXPECT_LT(k, 200);
  }
  EXPECT_GT(tested, 400);
}

TEST(StopLaw, TheBackupCheckAcceptsBrakingFromCruiseWithNothingAround) {
  // The stop's last period ends where q = 2v + aT is zero up to rounding: the check must see a landing.
  const Msttr model;
  BackupSettings settings;
  BackupCheck<Msttr, 4, 4> check(model, settings);
  check.add_limit(Msttr::kA, 1.0);
  check.prepare(nullptr, nullptr, 0, nullptr);
  for (double v = 0.3; v < 6.0; v += 0.37)
    for (double a = -0.9; a <= 0.9; a += 0.3) {
      Msttr::State x = Msttr::State::Zero();
      x[Msttr::kV] = v;
      x[Msttr::kA] = a;
      const Msttr::Input u = fail_safe_input(model, &x, Msttr::Input::Zero(), settings.period);
      const BackupVerdict verdict = check.verify(x, u);
      EXPECT_TRUE(verdict.safe()) << "v " << v << " a " << a << ": " << to_string(verdict.violation) << " at "
                                  << verdict.time << " s";
    }
}

}  // namespace
}  // namespace mcbf
