#pragma once
// The controller daemon's watchdog on the state stream. Time is passed in (seconds on a monotonic
// clock), so the behaviour is tested without sleeping.
//
//   no valid state for longer than `timeout` (counted from the last one, or from start)
//        → stale: a fail-safe command is due at once, then every `period` while it stays stale;
//   a valid state arrives → fed: not stale; the caller answers the state normally.
// A state stream that never started is stale too: a vehicle waiting for its controller gets the
// fail-safe command, not silence.

#include <algorithm>
#include <cmath>

namespace mcbf {

class Watchdog {
 public:
  /// timeout > 0 and period > 0 [s]; `now` is the start time.
  Watchdog(double timeout, double period, double now) : timeout_(timeout), period_(period), last_feed_(now) {}

  /// A valid state arrived at `now`. Returns true when this ends a stale episode.
  bool feed(double now) {
    const bool was_stale = stale_;
    last_feed_ = now;
    stale_ = false;
    return was_stale;
  }

  /// True when a fail-safe command is due at `now` (and records that it is sent).
  bool fail_safe_due(double now) {
    if (now - last_feed_ <= timeout_) return false;
    if (!stale_) {
      stale_ = true;
      next_fail_safe_ = now;
    }
    if (now + 1e-9 < next_fail_safe_) return false;
    // Keep the period's phase; after a long stall (a suspended process) restart it from now.
    next_fail_safe_ = std::max(next_fail_safe_ + period_, now);
    if (next_fail_safe_ <= now) next_fail_safe_ = now + period_;
    return true;
  }

  /// Seconds from `now` until the watchdog next needs attention (for the poll timeout), >= 0.
  double time_to_next_event(double now) const {
    const double t = stale_ ? next_fail_safe_ : last_feed_ + timeout_ + 1e-6;
    return std::max(0.0, t - now);
  }

  bool stale() const { return stale_; }
  double timeout() const { return timeout_; }
  double period() const { return period_; }

 private:
  double timeout_;
  double period_;
  double last_feed_;
  double next_fail_safe_ = 0.0;
  bool stale_ = false;
};

}  // namespace mcbf
